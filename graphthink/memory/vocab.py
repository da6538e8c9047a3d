"""The domain's object vocabulary: key-object extraction from instructions and physical-plausibility rules.

Key objects (paper 3.3 (i)) are the types an instruction mentions, matched against the domain's meta-class
members (CamelCase split, concatenated and plural forms) and the declared synonyms in data/alfred_words.json,
plus the objects the asked-for subtasks need (the Knife for slicing, the default Microwave for heating: read
from the subtasks' preconditions and defaults). Restricted to the scene's types when those are known.

Plausibility rules come from ALFRED's data (domains/data/alfred_classes.json): only pickupable or portable
objects are ever in/on something; a receptacle accepts only the types in VAL_RECEPTACLE_OBJECTS.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

from graphthink.domain import resource
from gtdomain.ir import Domain

WORDS_FILE = Path(__file__).with_name("data") / "alfred_words.json"
CLASSES_FILE = resource("domains/data/alfred_classes.json")
_WORD = re.compile(r"[a-z]+")


def camel_words(name: str) -> list[str]:
    """`CounterTop` -> ['counter', 'top']; `TVStand` -> ['tv', 'stand']."""
    return [w.lower() for w in re.findall(r"[A-Z]+(?=[A-Z][a-z])|[A-Z]?[a-z]+|[A-Z]+|\d+", name)]


def plural(word: str) -> str:
    return word + ("es" if word.endswith(("s", "x", "ch", "sh", "o")) else "s")


@dataclass(frozen=True)
class KeyObjects:
    """`types`: the key object types; `mentions`: each matched phrase -> the types it may denote (in the scene
    when known), in instruction order; `subtasks`: subtasks the instruction's verbs ask for."""

    types: frozenset[str]
    mentions: tuple[tuple[str, tuple[str, ...]], ...]
    subtasks: tuple[str, ...] = ()

    def to_json(self) -> dict:
        return {"types": sorted(self.types), "mentions": [[p, list(t)] for p, t in self.mentions],
                "subtasks": list(self.subtasks)}


class Vocabulary:
    def __init__(self, domain: Domain, classes_file: Path = CLASSES_FILE, words_file: Path = WORDS_FILE) -> None:
        self.domain = domain
        self.classes = json.loads(classes_file.read_text(encoding="utf-8"))
        self.words = json.loads(words_file.read_text(encoding="utf-8"))

    # --- classes ----------------------------------------------------------------------------------------
    def members(self, metaclass: str) -> frozenset[str]:
        m = self.domain.metaclass_by_name.get(metaclass)
        return frozenset(m.members) if m else frozenset()

    @cached_property
    def portable(self) -> frozenset[str]:
        """Types that can be in/on something: pickupable objects and portable containers."""
        return self.members("obj") | self.members("mov")

    @cached_property
    def receptacle_objects(self) -> dict[str, frozenset[str]]:
        return {r: frozenset(objs) for r, objs in self.classes.get("receptacle_objects", {}).items()}

    @cached_property
    def receptacles(self) -> frozenset[str]:
        return self.members("rec") | self.members("mov") | frozenset(self.receptacle_objects)

    @cached_property
    def openable(self) -> frozenset[str]:
        return frozenset(self.classes.get("openable", ()))

    @cached_property
    def closable(self) -> frozenset[str]:
        """Fixed receptacles that can be closed and so hide what is inside (portable boxes are left open)."""
        return self.openable - self.portable

    @cached_property
    def all_types(self) -> frozenset[str]:
        return frozenset(x for m in self.domain.metaclasses for x in m.members) | self.receptacles

    def plausible(self, subject_type: str, relation: str, object_type: str) -> str:
        """"" when (subject, relation, object) is physically plausible, else why not."""
        if relation == "near":
            return "" if subject_type != object_type else "an object is not near itself"
        if relation == "held":
            return "" if subject_type in self.portable else f"{subject_type} cannot be picked up"
        if subject_type not in self.portable:
            return f"{subject_type} is fixed: it is never {relation} another object"
        if object_type not in self.receptacles:
            return f"{object_type} is not a receptacle"
        allowed = self.receptacle_objects.get(object_type)
        if allowed is not None and subject_type not in allowed:
            return f"ALFRED never puts {subject_type} {relation} {object_type}"
        if subject_type == object_type:
            return "an object is not inside itself"
        return ""

    def can_hold(self, receptacle: str, obj: str) -> bool:
        allowed = self.receptacle_objects.get(receptacle)
        return allowed is not None and obj in allowed

    # --- words ------------------------------------------------------------------------------------------
    @cached_property
    def phrases(self) -> dict[str, tuple[str, ...]]:
        """Lower-case phrase -> types it denotes (type names, CamelCase splits, plurals, synonyms)."""
        table: dict[str, set[str]] = {}

        def put(phrase: str, types: Iterable[str]) -> None:
            for p in (phrase, plural(phrase)):
                table.setdefault(p, set()).update(types)

        for t in self.all_types:
            parts = camel_words(t)
            put(" ".join(parts), [t])
            put("".join(parts), [t])
        for phrase, types in self.words["synonyms"].items():
            put(phrase, [x for x in types if x in self.all_types])
        return {p: tuple(sorted(v)) for p, v in table.items() if v}

    def key_objects(self, instruction: str, scene_types: Iterable[str] | None = None) -> KeyObjects:
        """Key object types of an instruction (longest phrase match first), restricted to `scene_types`."""
        scene = frozenset(scene_types) if scene_types is not None else None
        tokens = _WORD.findall(instruction.lower())
        longest = max((len(p.split()) for p in self.phrases), default=1)
        mentions, verbs, i = [], [], 0
        while i < len(tokens):
            for n in range(min(longest, len(tokens) - i), 0, -1):
                phrase = " ".join(tokens[i:i + n])
                if phrase in self.phrases:
                    types = self.phrases[phrase]
                    if scene is not None:
                        types = tuple(t for t in types if t in scene) or ()
                    if types:
                        mentions.append((phrase, types))
                    i += n
                    break
            else:
                verb = self.words["verbs"].get(tokens[i])
                if verb and verb in self.domain.subtask_by_name and verb not in verbs:
                    verbs.append(verb)
                i += 1
        keys = {t for _, types in mentions for t in types}
        for verb in verbs:
            keys |= self._needed_by(verb, scene)
        keys |= {t + "Sliced" for t in keys if "SliceObject" in verbs and t + "Sliced" in self.all_types}
        return KeyObjects(frozenset(keys), tuple(mentions), tuple(verbs))

    def _needed_by(self, subtask: str, scene: frozenset[str] | None) -> set[str]:
        """Constants in a subtask's preconditions and its parameters' defaults (present in the scene)."""
        sub = self.domain.subtask_by_name[subtask]
        out = {p.default for p in sub.params if p.default}
        for lit in sub.pre:
            out |= {a.value for a in lit.args if a.kind == "const"}
        if scene is not None:
            kept = {t for t in out if t in scene}
            for p in sub.params:  # a default absent from the scene: any present member of that class
                if p.default and p.default not in scene:
                    alts = self.alternatives(p.default)
                    kept |= {m for c in p.classes for m in self.members(c) if m in scene and m in alts}
            out = kept
        return out

    def alternatives(self, default: str) -> frozenset[str]:
        """Types that serve the same purpose as a spec default (FloorLamp for DeskLamp), from spec_targets."""
        for group in self.classes.get("spec_targets", {}).values():
            if default in group:
                return frozenset(group)
        return frozenset({default})
