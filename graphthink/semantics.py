"""Grounded semantics of a compiled domain: bind plan steps, check preconditions, progress states.

Plan steps name object types (`PutObject(Apple, CounterTop)`); a `spec` parameter with a default may be
omitted (`HeatObject(Potato)` means `HeatObject(Potato, Microwave)`). A state maps ground atoms
(`("in", "Apple", "CounterTop")`) to a count, so `in(o, r) * 2` goals can be checked at the type level.
The initial state is the domain's `init` plus `exists(o)` for every non-derived object in the scene.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from enum import Enum

from compiler.ir import Domain, Literal, Subtask
from graphthink.plan import Step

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


def apply(state: State, binding: Binding) -> State:
    counts = state.counts()
    for lit in binding.subtask.post:
        atom = lit.ground(binding.values)
        counts[atom] = counts.get(atom, 0) + 1 if lit.positive else 0
    return State.of(counts)
