"""Ground plan steps in a VirtualHome scene: subtask -> translation -> script lines with instance ids.

Plan steps name object types. For domains/virtualhome.gt they are VirtualHome classes written as identifiers
(`washing_machine`, `band_aids` for `band-aids`); for the cross-domain layer (alfred_virtualhome.gt) ALFRED
types (`CounterTop`) are first mapped through domains/data/virtualhome_names.json (`kitchen_counter`). An
instance is chosen per class when the step is executed, from what the scene and the plan show (never the GT
program's ids), in this order of preference:
1. one in the agent's hands (one not in its hands when the step grabs it -- unless the agent sits or lies and
   none other is within its reach: it grabs what it holds again, an additional step, rather than get up);
2. for a grab, the instance the plan last put down (`PickUp(cup); Put(cup, sink); PickUp(cup)` takes the same
   cup again) unless the plan's next placement of that class puts it where that instance already lies
   (`Put(plate, dishwasher)` twice: two plates);
3. for a seated agent, one within its reach, then one in its room;
4. one the step would change (`SwitchOn(light)`: a light that is off; `Open(fridge)`: a closed one), from the
   subtask's effects on its first argument and the instances' states as they are now;
5. one the same subtask has not taken yet (`SwitchOn(light)` twice: two lights) -- unless the subtask only
   observes or works its object (`OBSERVING`: `Type(keyboard)` twice types on the same keyboard again);
6. one in the agent's room; then the lowest id.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

from graphthink.domain import resource
from graphthink.envs.virtualhome.resources import identifier
from graphthink.envs.virtualhome.states import STATE_OF
from graphthink.plan import Step
from graphthink.semantics import BindStatus, bind
from gtdomain.ir import Domain, Subtask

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

    def __init__(self, graph: Mapping, char_id: int | None = None, plan: Sequence[Step] = ()):
        nodes = graph["nodes"]
        self._by_ident: dict[str, list[dict]] = {}
        for n in nodes:
            if n["class_name"] != "character":
                self._by_ident.setdefault(identifier(n["class_name"]), []).append(n)
        char = char_id if char_id is not None else next(n["id"] for n in nodes if n["class_name"] == "character")
        self._rooms = {n["id"] for n in nodes if n["category"] == "Rooms"}
        self._room_of = {e["from_id"]: e["to_id"] for e in graph["edges"]
                         if e["relation_type"] == "INSIDE" and e["to_id"] in self._rooms}
        self._char_room = self._room_of.get(char)
        self._states = {n["id"]: frozenset(n["states"]) for n in nodes}
        self._at_hand: frozenset[int] | None = None  # what a seated agent can reach (None: it stands)
        self.plan = tuple(plan)  # the whole plan being grounded (what a repeated grab means depends on it)
        self.used: dict[str, set[int]] = {}  # subtask -> instances it already took as its first argument
        self.last: dict[str, int] = {}  # subtask -> the instance it took last as its first argument
        self.released: dict[str, tuple[int, str]] = {}  # plan name -> (instance last put down, where)

    def moved(self, graph: Mapping) -> None:
        """Follow the agent into the room it is in now (instances there are preferred) and the instances' states
        as they are now."""
        char = next(n["id"] for n in graph["nodes"] if n["class_name"] == "character")
        self._states = {n["id"]: frozenset(n["states"]) for n in graph["nodes"]}
        seated = bool({"SITTING", "LYING"} & self._states.get(char, frozenset()))
        self._at_hand = frozenset(e["to_id"] for e in graph["edges"] if e["from_id"] == char
                                  and e["relation_type"] == "CLOSE") if seated else None
        self._char_room = next((e["to_id"] for e in graph["edges"] if e["from_id"] == char
                                and e["relation_type"] == "INSIDE" and e["to_id"] in self._rooms), self._char_room)

    def classes(self) -> tuple[str, ...]:
        return tuple(sorted(self._by_ident))

    def candidates(self, name: str) -> tuple[str, ...]:
        return (identifier(name), *(identifier(c) for c in name_map().get(name, ())))

    def resolve(self, name: str, held: frozenset[int] = frozenset(), grab: bool = False,
                used: frozenset[int] = frozenset(), again: int | None = None,
                sets: frozenset[str] = frozenset()) -> Obj:
        """An instance of `name` by the module doc's order; `again` is rule 2's instance (or the one an observing
        step took last), `sets` the states the step gives it (rule 4), `used` rule 5's instances."""
        seated = self._at_hand is not None
        for ident in self.candidates(name):
            nodes = self._by_ident.get(ident)
            if not nodes:
                continue

            def rank(n: dict) -> tuple:
                in_hand = n["id"] in held
                elsewhere = self._room_of.get(n["id"]) != self._char_room
                unchanged = bool(sets) and sets <= self._states.get(n["id"], frozenset())
                out_of_reach = seated and n["id"] not in self._at_hand
                return (grab and out_of_reach and not in_hand, in_hand if grab else not in_hand, n["id"] != again,
                        out_of_reach, seated and elsewhere, unchanged, n["id"] in used, elsewhere, n["id"])

            pick = min(nodes, key=rank)
            return Obj(pick["class_name"], pick["id"])
        tried = ", ".join(dict.fromkeys(self.candidates(name)))
        raise GroundingError("hallucination", f"no '{name}' in this scene (looked for: {tried})")

    def regrab(self, domain: Domain, name: str, index: int) -> int | None:
        """The instance of `name` that step `index` grabs again: the one the plan last put down, unless the plan's
        next placement of `name` goes where that one lies (a repeated delivery means another instance)."""
        last = self.released.get(name)
        if last is None:
            return None
        nxt = next((p for s in self.plan[index + 1:] if (p := placement(domain, s)) and p[0] == name), None)
        return None if nxt is not None and nxt[1] == last[1] else last[0]


PLACING = ("PUTBACK", "PUTIN")
# VirtualHome script actions that leave their object's state as it was: a subtask made of these alone, repeated
# on a class, means the instance it took last (looking at the computer again), not another one
OBSERVING = frozenset({"WALK", "RUN", "FIND", "TURNTO", "LOOKAT", "WATCH", "POINTAT", "TOUCH", "TYPE", "READ"})


def _translated(domain: Domain, step: Step):
    """(bound step, its translation, translation parameter -> plan name), or None if it does not bind."""
    bound = bind(domain, step)
    tr = domain.translations.get(TARGET, {}).get(step.action)
    if bound.binding is None or tr is None:
        return None
    values = {prm: bound.binding.values[p.name] for prm, p in zip(tr.params, bound.binding.subtask.params,
                                                                   strict=True)}
    return bound.binding, tr, values


def placement(domain: Domain, step: Step) -> tuple[str, str] | None:
    """(object, receptacle) plan names that a step puts down (its translation's PUTBACK/PUTIN), if any."""
    hit = _translated(domain, step)
    if hit is None:
        return None
    _, tr, values = hit
    put = next((s for s in tr.steps if s.action in PLACING and len(s.args) == 2), None)
    return (put.args[0].ground(values), put.args[1].ground(values)) if put else None


def _state_effects(subtask: Subtask) -> frozenset[str]:
    """The VirtualHome states a subtask's effects give its first argument (`SwitchOn(x)`: ON)."""
    if not subtask.params:
        return frozenset()
    first = subtask.params[0].name
    return frozenset(STATE_OF[(lit.predicate, lit.positive)] for lit in subtask.post
                     if len(lit.args) == 1 and lit.args[0].kind == "param" and lit.args[0].value == first
                     and not lit.args[0].suffix and (lit.predicate, lit.positive) in STATE_OF)


def expand(domain: Domain, step: Step, index: int, grounder: Grounder,
           held: frozenset[int] = frozenset()) -> list[Line]:
    """The script lines of one plan step (its `translate virtualhome` expansion), grounded in the current state."""
    hit = _translated(domain, step)
    if hit is None:
        bound = bind(domain, step)
        if bound.binding is not None:
            raise GroundingError("hallucination", f"'{step.action}' has no translation to {TARGET}")
        category = "hallucination" if bound.status is BindStatus.UNKNOWN_SUBTASK else "argument_count"
        raise GroundingError(category, bound.message)
    binding, tr, values = hit
    grabbed = {s.args[0].ground(values) for s in tr.steps if s.action == "GRAB" and s.args}
    first = binding.values[binding.subtask.params[0].name] if binding.subtask.params else None
    sets = _state_effects(binding.subtask)
    used = grounder.used.setdefault(step.action, set())
    observing = all(s.action in OBSERVING for s in tr.steps)
    cache: dict[str, Obj] = {}
    lines = []
    for s in tr.steps:
        objs = []
        for term in s.args:
            name = term.ground(values)
            if name not in cache:
                # a repeated step on the same class means another instance (SwitchOn(light) twice: two lights),
                # except a grab of what the plan put down (Grounder.regrab) or a step that only observes or
                # works its object (the instance it took last)
                again = grounder.regrab(domain, name, index) if name in grabbed else None
                if observing and name == first:
                    again = grounder.last.get(step.action)
                mine = name == first
                cache[name] = grounder.resolve(name, held, grab=name in grabbed, again=again,
                                               used=frozenset(used) if mine and not observing else frozenset(),
                                               sets=sets if mine else frozenset())
            objs.append(cache[name])
        lines.append(Line(s.action, tuple(objs), index))
        if s.action in PLACING and len(s.args) == 2:
            grounder.released[s.args[0].ground(values)] = (objs[0].id, s.args[1].ground(values))
    if first is not None and first in cache:
        used.add(cache[first].id)
        grounder.last[step.action] = cache[first].id
    return lines
