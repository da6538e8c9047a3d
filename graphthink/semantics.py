"""Grounded semantics of a compiled domain: bind plan steps, check preconditions, progress states.

Plan steps name object types (`PutObject(Apple, CounterTop)`); a `spec` parameter with a default may be
omitted (`HeatObject(Potato)` means `HeatObject(Potato, Microwave)`). A state maps ground atoms
(`("in", "Apple", "CounterTop")`) to a count, so `in(o, r) * 2` goals can be checked at the type level.
The initial state is the domain's `init` plus `exists(o)` for every non-derived object in the scene.

Effects delete first, then add. A negative effect with a wildcard (`not in(o, _)`: the picked-up object is in
nothing any more) takes one instance of `o` out of where the fewest are, unless fewer instances of `o` are
placed than are known to exist (`exists(o)` counts them; a counted goal `in(o, r) * 2` says there are two), in
which case the agent may take one that is still unplaced.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from enum import Enum

from graphthink.plan import Step
from gtdomain.ir import Domain, Literal, Subtask

Atom = tuple[str, ...]
EnvObjects = Mapping[str, Iterable[str]]


@dataclass(frozen=True)
class State:
    atoms: frozenset[tuple[Atom, int]]

    @classmethod
    def of(cls, counts: Mapping[Atom, int]) -> State:
        return cls(frozenset((a, c) for a, c in counts.items() if c > 0))

    def counts(self) -> dict[Atom, int]:
        return dict(self.atoms)

    def holds(self, atom: Atom, count: int = 1) -> bool:
        return self.counts().get(atom, 0) >= count


def class_members(domain: Domain, env_objects: EnvObjects, classes: Iterable[str]) -> set[str]:
    """The scene's objects that belong to any of `classes`: listed under one of them, or listed under any
    meta-class and a member of one of them in the domain (a scene listed as {"obj": [...], "mov": ["Mug"]}
    still has a heatable Mug)."""
    wanted = set(classes)
    listed = {n for c in wanted for n in env_objects.get(c, ())}
    members = {m for c in wanted if c in domain.metaclass_by_name for m in domain.metaclass_by_name[c].members}
    return listed | {n for names in env_objects.values() for n in names if n in members}


def is_derived(domain: Domain, name: str) -> bool:
    return any(name.endswith(s) and len(name) > len(s) for s in domain.derived_suffixes)


def initial_state(domain: Domain, env_objects: EnvObjects, extra: Iterable[Atom] = ()) -> State:
    counts: dict[Atom, int] = {}
    for lit in domain.init:
        if lit.positive:
            counts[lit.ground({})] = 1
    if any(p.name == "exists" for p in domain.predicates):
        for names in env_objects.values():
            for name in names:
                if not is_derived(domain, name):
                    counts[("exists", name)] = 1
    for atom in extra:
        counts[atom] = counts.get(atom, 0) + 1
    return State.of(counts)


@dataclass(frozen=True)
class Binding:
    subtask: Subtask
    values: dict[str, str]


class BindStatus(str, Enum):
    OK = "ok"
    UNKNOWN_SUBTASK = "unknown_subtask"
    ARITY = "arity"  # too many arguments, or a parameter without a default left out


@dataclass(frozen=True)
class BindResult:
    """The outcome of `bind`: a binding (`ok`), or the status and message saying why there is none."""

    status: BindStatus
    binding: Binding | None = None
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.binding is not None


def bind(domain: Domain, step: Step) -> BindResult:
    """Bind a step's arguments to the subtask's parameters (defaults filled), or say why not."""
    sub = domain.subtask_by_name.get(step.action)
    if sub is None:
        return BindResult(BindStatus.UNKNOWN_SUBTASK, message=f"unknown subtask '{step.action}'")
    args = list(step.args)
    arity = BindResult(BindStatus.ARITY, message=f"{sub.name} takes {len(sub.params)} argument(s), {len(args)} given")
    if len(args) > len(sub.params):
        return arity
    values = {}
    for i, prm in enumerate(sub.params):
        if i < len(args):
            values[prm.name] = args[i]
        elif prm.default is not None:
            values[prm.name] = prm.default
        else:
            return arity
    return BindResult(BindStatus.OK, Binding(sub, values))


def canonical(domain: Domain, step: Step) -> Step:
    """The step with default arguments written out (`HeatObject(Potato)` -> `HeatObject(Potato, Microwave)`)."""
    b = bind(domain, step).binding
    if b is None:
        return step
    return Step(step.action, tuple(b.values[p.name] for p in b.subtask.params))


def unmet(state: State, lits: Iterable[Literal], values: dict[str, str]) -> list[Literal]:
    counts = state.counts()
    out = []
    for lit in lits:
        have = counts.get(lit.ground(values), 0)
        if (have < lit.count) if lit.positive else have > 0:
            out.append(lit)
    return out


WILDCARD = "_"


def matches(pattern: Atom, atom: Atom) -> bool:
    """Does a ground atom fit a pattern whose `_` arguments stand for anything?"""
    return len(pattern) == len(atom) and all(p in (WILDCARD, a) for p, a in zip(pattern, atom, strict=True))


def take_out(counts: dict[Atom, int], pattern: Atom) -> None:
    """Apply a wildcard delete (`("in", "Mug", "_")`) to atom counts, in place (see the module docstring)."""
    hits = sorted(a for a, c in counts.items() if c > 0 and matches(pattern, a))
    subject = next((x for x in pattern[1:] if x != WILDCARD), None)
    known = max(1, counts.get(("exists", subject), 0)) if subject is not None else 1
    if not hits or sum(counts[a] for a in hits) < known:
        return
    # Which instance is taken is unknown at the type level: one from where the fewest are (a pair being
    # gathered in one place is not undone), ties in name order.
    counts[min(hits, key=lambda a: counts[a])] -= 1


def effect(counts: dict[Atom, int], post: Iterable[Literal], values: Mapping[str, str],
           cap: Mapping[Atom, int] | None = None) -> None:
    """Apply effects to atom counts in place: deletes (wildcard ones through `take_out`), then adds
    (`cap`: the most an atom may count)."""
    lits = list(post)
    for lit in lits:
        if not lit.positive:
            atom = lit.ground(values)
            if WILDCARD in atom[1:]:
                take_out(counts, atom)
            else:
                counts[atom] = 0
    for lit in lits:
        if lit.positive:
            atom = lit.ground(values)
            counts[atom] = counts.get(atom, 0) + 1 if cap is None else min(counts.get(atom, 0) + 1, cap.get(atom, 1))


def apply(state: State, binding: Binding) -> State:
    counts = state.counts()
    effect(counts, binding.subtask.post, binding.values)
    return State.of(counts)


def instance_atoms(goal: Iterable[tuple[Atom, int, bool]]) -> list[Atom]:
    """Extra `exists(o)` atoms for a goal's counted literals: `in(o, r) * 2` means the scene has two `o`s.
    `goal` yields (atom, count, positive); pass the result as `initial_state(..., extra=...)`."""
    out: list[Atom] = []
    for atom, count, positive in goal:
        if positive and count > 1 and len(atom) > 1:
            out += [("exists", atom[1])] * (count - 1)
    return out

