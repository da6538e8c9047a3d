"""What a planner sees of a VirtualHome task, in a domain's own names.

For domains/virtualhome.gt plan-level names are VirtualHome classes (identifiers); for the cross-domain layer
an ALFRED type stands for the VirtualHome classes the name map gives it (`CounterTop` -> `kitchen_counter`),
and classes with no ALFRED counterpart keep their VirtualHome name where the layer declares them (laundry).
From the scene graph come `env_objects` (meta-class -> names present), the initial facts (`is_on`, `opened`,
`plugged`, `on`, `inside`, `in` for the objects listed) and the goal as ground literals of the domain (a garment
ON the character is `wearing(x)`).

The planner is shown `scene_objects(graph, instruction)`: every object of the scene but the character and the
house's structure (walls, floors, ceiling, doors, windows: no program acts on them; shown where the instruction
names them) — chosen from the scene and the instruction only, never from the goal or the GT program.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from graphthink.envs.virtualhome.goals import Goal
from graphthink.envs.virtualhome.grounding import name_map
from graphthink.envs.virtualhome.resources import identifier
from graphthink.envs.virtualhome.states import STATE_PREDICATES
from graphthink.simulate import GoalAtom
from gtdomain.ir import Domain

Atom = tuple[str, ...]
CHAR_STATES = {"SITTING": "sitting", "LYING": "lying"}
CHAR_EDGES = {"HOLDS_RH": "holding", "HOLDS_LH": "holding", "FACING": "facing", "CLOSE": "at", "ON": "seated",
              "INSIDE": "at"}
# EAI action-goal groups -> the domain's "thing done" predicate
ACTION_PREDICATES = {"LOOKAT": "looked", "WATCH": "looked", "READ": "looked", "TOUCH": "touched", "PUSH": "touched",
                     "WASH": "washed", "RINSE": "washed", "SCRUB": "washed", "WIPE": "washed", "TYPE": "typed",
                     "GRAB": "grabbed", "DRINK": "drank", "POUR": "poured", "SLEEP": "slept",
                     "SWITCHOFF": "switched_off"}


STRUCTURE = frozenset({"Walls", "Floor", "Floors", "Ceiling", "Doors", "Windows"})  # graph node categories


def scene_objects(graph: Mapping, instruction: str) -> list[int]:
    """The instances a planner is shown (see the module doc), in graph order."""
    words = {w.removesuffix("s") for w in re.findall(r"[a-z]+", instruction.lower())}
    return [n["id"] for n in graph["nodes"] if n["class_name"] != "character"
            and (n["category"] not in STRUCTURE or set(identifier(n["class_name"]).split("_")) & words)]


class Naming:
    """Plan-level names of VirtualHome classes for one domain."""

    def __init__(self, domain: Domain):
        self.members = {m for mc in domain.metaclasses for m in mc.members}
        self.reverse: dict[str, str] = {}
        ranked = sorted((rank, alfred, c) for alfred, classes in name_map().items() if alfred in self.members
                        for rank, c in enumerate(classes))
        for _, alfred, c in ranked:  # a class goes to the type that names it first (computer: Computer, not Laptop)
            self.reverse.setdefault(identifier(c), alfred)

    def plan_name(self, class_name: str) -> str | None:
        ident = identifier(class_name)
        if ident in self.members:
            return ident
        return self.reverse.get(ident)


@dataclass(frozen=True)
class SceneView:
    env_objects: dict[str, list[str]]
    initial: tuple[Atom, ...]
    goal: tuple[GoalAtom, ...]
    inexpressible: tuple[str, ...]  # goal conditions the domain has no predicate for


def _has(domain: Domain, predicate: str, arity: int) -> bool:
    return any(p.name == predicate and len(p.params) == arity for p in domain.predicates)


def _relation(domain: Domain, relation: str) -> str | None:
    """The predicate of an object-object edge: on/inside where declared, else ALFRED's in(x, r)."""
    own = {"ON": "on", "INSIDE": "inside"}.get(relation)
    if own and _has(domain, own, 2):
        return own
    return "in" if relation in ("ON", "INSIDE") and _has(domain, "in", 2) else None


def scene_view(domain: Domain, graph: Mapping, object_ids: Iterable[int], goal: Goal | None = None) -> SceneView:
    """`graph` restricted to `object_ids` in `domain`'s names, with `goal` as ground literals (none without)."""
    naming = Naming(domain)
    nodes = {n["id"]: n for n in graph["nodes"]}
    char = next(n["id"] for n in graph["nodes"] if n["class_name"] == "character")
    ids = [i for i in dict.fromkeys(object_ids) if i in nodes and i != char]
    names = {i: naming.plan_name(nodes[i]["class_name"]) for i in ids}
    env: dict[str, list[str]] = {}
    for mc in domain.metaclasses:
        present = sorted({n for n in names.values() if n in mc.members})
        if present:
            env[mc.name] = present
    initial: list[Atom] = []
    for i, name in names.items():
        for state in nodes[i]["states"]:
            pred, positive = STATE_PREDICATES.get(state, ("", False))
            if positive and name and _has(domain, pred, 1):
                initial.append((pred, name))
    for e in graph["edges"]:
        a, b = names.get(e["from_id"]), names.get(e["to_id"])
        pred = _relation(domain, e["relation_type"])
        if a and b and pred:
            initial.append((pred, a, b))
    initial += _character_atoms(domain, nodes[char], graph["edges"], names)
    atoms, missing = _goal_atoms(domain, goal or Goal(), nodes, names, char)
    return SceneView(env, tuple(dict.fromkeys(initial)), atoms, missing)


def _character_atoms(domain: Domain, char: Mapping, edges: Iterable[Mapping], names: Mapping[int, str | None]
                     ) -> list[Atom]:
    """What the scene says of the agent itself: seated or lying (and so resting), the objects in its hands."""
    out: list[Atom] = []
    for state in char["states"]:
        if state in CHAR_STATES:
            out += [(p,) for p in (CHAR_STATES[state], "resting") if _has(domain, p, 0)]
    for e in edges:
        held = names.get(e["to_id"])
        if e["from_id"] == char["id"] and e["relation_type"] in ("HOLDS_RH", "HOLDS_LH") and held \
                and _has(domain, "holding", 1):
            out.append(("holding", held))
    return out


def _goal_atoms(domain: Domain, goal: Goal, nodes: Mapping, names: Mapping[int, str | None],
                char: int) -> tuple[tuple[GoalAtom, ...], tuple[str, ...]]:
    naming = Naming(domain)

    def name(i: int) -> str | None:
        return names.get(i) or (naming.plan_name(nodes[i]["class_name"]) if i in nodes else None)

    out: list[GoalAtom] = []
    missing: list[str] = []
    for g in goal.nodes:
        if g.id == char and g.state in CHAR_STATES and _has(domain, CHAR_STATES[g.state], 0):
            out.append(GoalAtom((CHAR_STATES[g.state],)))
            continue
        pred, positive = STATE_PREDICATES.get(g.state, ("", True))
        if name(g.id) and _has(domain, pred, 1):
            out.append(GoalAtom((pred, name(g.id)), 1, positive))  # type: ignore[arg-type]
        else:
            missing.append(g.text())
    for e in goal.edges:
        if e.to_id == char and e.relation == "ON" and name(e.from_id) and _has(domain, "wearing", 1):
            out.append(GoalAtom(("wearing", name(e.from_id))))  # type: ignore[arg-type]
            continue
        if e.from_id == char:
            pred = CHAR_EDGES.get(e.relation, "")
            if name(e.to_id) and _has(domain, pred, 1):
                out.append(GoalAtom((pred, name(e.to_id))))  # type: ignore[arg-type]
                continue
        else:
            pred = _relation(domain, e.relation) or ""
            if name(e.from_id) and name(e.to_id) and pred:
                out.append(GoalAtom((pred, name(e.from_id), name(e.to_id))))  # type: ignore[arg-type]
                continue
        missing.append(e.text())
    for a in goal.actions:
        pred = next((ACTION_PREDICATES[o] for o in a.options if o in ACTION_PREDICATES
                     and _has(domain, ACTION_PREDICATES[o], 0)), None)
        if pred:
            out.append(GoalAtom((pred,)))
        else:
            missing.append("action " + a.text())
    counts = Counter(out)  # two plates in the dishwasher: on(plate, dishwasher) * 2
    return tuple(GoalAtom(a.atom, n if a.positive else 1, a.positive) for a, n in counts.items()), tuple(missing)
