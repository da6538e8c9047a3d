"""Ground plan steps in a VirtualHome scene: subtask -> translation -> script lines with instance ids.

Plan steps name object types. For domains/virtualhome.gt they are VirtualHome classes written as identifiers
(`washing_machine`, `band_aids` for `band-aids`); for the cross-domain layer (alfred_virtualhome.gt) ALFRED
types (`CounterTop`) are first mapped through domains/data/virtualhome_names.json (`kitchen_counter`). An
instance is chosen per class when the step is executed: one in the agent's hands (one not in its hands when the
step grabs it), then the task's own objects (the ones its instruction is about, as EAI's prompts list them),
then one in the agent's room, then the lowest id.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

from graphthink.domain import resource
from graphthink.envs.virtualhome.resources import identifier
from graphthink.plan import Step
from graphthink.semantics import BindStatus, bind
from gtdomain.ir import Domain

TARGET = "virtualhome"
NAMES_JSON = resource("domains/data/virtualhome_names.json")


@lru_cache(maxsize=1)
def name_map() -> dict[str, tuple[str, ...]]:
    """ALFRED type -> VirtualHome classes, most preferred first."""
    data = json.loads(NAMES_JSON.read_text(encoding="utf-8"))["alfred"]
    return {k: tuple(v) for k, v in data.items()}


@dataclass(frozen=True)
class Obj:
    class_name: str
    id: int

    def text(self) -> str:
        return f"<{self.class_name}> ({self.id})"


@dataclass(frozen=True)
class Line:
    """One script line of a grounded plan, with the plan step it came from."""

    action: str
    objects: tuple[Obj, ...]
    step: int

    def text(self) -> str:
        return " ".join([f"[{self.action}]", *(o.text() for o in self.objects)])


class GroundingError(ValueError):
    """A step cannot be grounded. `category` is "hallucination" or "argument_count"."""

    def __init__(self, category: str, message: str):
        super().__init__(message)
        self.category = category


class Grounder:
    """Resolves plan-level names to instances of one scene graph."""

    def __init__(self, graph: Mapping, preferred: Mapping[str, Sequence[int]] | None = None,
                 char_id: int | None = None):
        nodes = graph["nodes"]
        self._by_ident: dict[str, list[dict]] = {}
        for n in nodes:
            if n["class_name"] != "character":
                self._by_ident.setdefault(identifier(n["class_name"]), []).append(n)
        self._preferred = {identifier(k): tuple(v) for k, v in (preferred or {}).items()}
        char = char_id if char_id is not None else next(n["id"] for n in nodes if n["class_name"] == "character")
        rooms = {n["id"] for n in nodes if n["category"] == "Rooms"}
        self._room_of = {e["from_id"]: e["to_id"] for e in graph["edges"]
                         if e["relation_type"] == "INSIDE" and e["to_id"] in rooms}
        self._char_room = self._room_of.get(char)
        self.used: dict[str, set[int]] = {}  # subtask -> instances it already took as its first argument

    def classes(self) -> tuple[str, ...]:
        return tuple(sorted(self._by_ident))

    def candidates(self, name: str) -> tuple[str, ...]:
        return (identifier(name), *(identifier(c) for c in name_map().get(name, ())))

    def resolve(self, name: str, held: frozenset[int] = frozenset(), grab: bool = False,
                used: frozenset[int] = frozenset()) -> Obj:
        """An instance of `name`: held ones first (not-held ones when it is to be grabbed), then ones not in `used`,
        then the task's own objects in order, then one in the agent's room, then the lowest id."""
        for ident in self.candidates(name):
            nodes = self._by_ident.get(ident)
            if not nodes:
                continue
            wanted = self._preferred.get(ident, ())

            def rank(n: dict, wanted: tuple[int, ...] = wanted) -> tuple:
                in_hand = n["id"] in held
                task = wanted.index(n["id"]) if n["id"] in wanted else len(wanted)
                return (in_hand if grab else not in_hand, n["id"] in used, task,
                        self._room_of.get(n["id"]) != self._char_room, n["id"])

            pick = min(nodes, key=rank)
            return Obj(pick["class_name"], pick["id"])
        tried = ", ".join(dict.fromkeys(self.candidates(name)))
        raise GroundingError("hallucination", f"no '{name}' in this scene (looked for: {tried})")


def expand(domain: Domain, step: Step, index: int, grounder: Grounder,
           held: frozenset[int] = frozenset()) -> list[Line]:
    """The script lines of one plan step (its `translate virtualhome` expansion), grounded in the current state."""
    bound = bind(domain, step)
    binding = bound.binding
    if binding is None:
        category = "hallucination" if bound.status is BindStatus.UNKNOWN_SUBTASK else "argument_count"
        raise GroundingError(category, bound.message)
    tr = domain.translations.get(TARGET, {}).get(step.action)
    if tr is None:
        raise GroundingError("hallucination", f"'{step.action}' has no translation to {TARGET}")
    values = {prm: binding.values[p.name] for prm, p in zip(tr.params, binding.subtask.params, strict=True)}
    grabbed = {s.args[0].ground(values) for s in tr.steps if s.action == "GRAB" and s.args}
    first = binding.values[binding.subtask.params[0].name] if binding.subtask.params else None
    used = grounder.used.setdefault(step.action, set())
    cache: dict[str, Obj] = {}
    lines = []
    for s in tr.steps:
        objs = []
        for term in s.args:
            name = term.ground(values)
            if name not in cache:
                # a repeated step on the same class means another instance: SwitchOn(light) twice, two lights;
                # PickUp(plate) twice, two plates
                cache[name] = grounder.resolve(name, held, grab=name in grabbed,
                                               used=frozenset(used) if name == first else frozenset())
            objs.append(cache[name])
        lines.append(Line(s.action, tuple(objs), index))
    if first is not None and first in cache:
        used.add(cache[first].id)
    return lines
