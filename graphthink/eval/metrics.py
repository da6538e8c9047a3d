"""Step-level fidelity of a plan, following the Embodied Agent Interface's runtime error taxonomy (missing step,
additional step, wrong order/transfer, affordance), measured on the simulate() trace with repair (a missing
precondition is counted once, then assumed, so one mistake does not cascade). Exact definitions: docs/eval.md.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from graphthink.plan import Step
from graphthink.semantics import Binding, EnvObjects, State, apply, canonical, unmet
from graphthink.simulate import GoalAtom, check_goal, simulate
from gtdomain.ir import Domain

Affords = Callable[[Step], bool]


@dataclass(frozen=True)
class Fidelity:
    missing: int
    additional: int
    wrong_transfer: int
    affordance: int
    plan_len: int
    gt_len: int

    @property
    def msr(self) -> float:
        return 1.0 if self.plan_len == 0 else min(1.0, self.missing / max(self.gt_len, 1))

    @property
    def asr(self) -> float:
        return self.additional / self.plan_len if self.plan_len else 0.0

    @property
    def wtr(self) -> float:
        return self.wrong_transfer / self.plan_len if self.plan_len else 0.0

    @property
    def aer(self) -> float:
        return self.affordance / self.plan_len if self.plan_len else 0.0


@dataclass(frozen=True)
class _Replay:
    missing: int
    wrong: frozenset[int]
    achieved: int


def _replay(domain: Domain, env_objects: EnvObjects, steps: Sequence[Step], goal: Sequence[GoalAtom]) -> _Replay:
    trace = simulate(domain, env_objects, steps, goal, repair=True)  # the goal's instances in the initial state
    adds = [frozenset(lit.ground(r.bound.binding.values) for lit in r.bound.binding.subtask.post if lit.positive)
            if r.bound.binding else frozenset() for r in trace.steps]
    missing, wrong = 0, set()
    for r in trace.steps:
        b = r.bound.binding
        if b is None:
            continue
        if r.index and r.edge is False:
            wrong.add(r.index)
        for lit in r.unmet:
            atom = lit.ground(b.values)
            if lit.positive and any(_fixes(r.before, trace.steps[j].bound.binding, atom)
                                    for j in range(r.index + 1, len(steps)) if atom in adds[j]):
                wrong.add(r.index)  # a later step would establish it here: the steps are in the wrong order
            else:
                missing += 1  # nothing in the plan establishes it: a step is missing
    reached = check_goal(goal, trace.final)
    return _Replay(missing + reached.units - reached.achieved, frozenset(wrong), reached.achieved)


def _fixes(state: State, b: Binding | None, atom: tuple[str, ...]) -> bool:
    """Would step `b`, moved to this point, run and establish `atom`?"""
    return b is not None and not unmet(state, b.subtask.pre, b.values) and apply(state, b).holds(atom)


def fidelity(domain: Domain, env_objects: EnvObjects, steps: Sequence[Step], gt: Sequence[Step],
             goal: Sequence[GoalAtom], affords: Affords | None = None) -> Fidelity:
    """Missing, additional, wrong-transfer and affordance errors of a plan (definitions in docs/eval.md)."""
    steps = [canonical(domain, s) for s in steps]
    trace = simulate(domain, env_objects, steps)
    affordance = sum(1 for r in trace.steps
                     if not r.bound.ok or r.absent or (affords is not None and not affords(r.step)))
    base = _replay(domain, env_objects, steps, goal)
    additional = 0
    for i in range(len(steps)):
        r = _replay(domain, env_objects, steps[:i] + steps[i + 1:], goal)
        if r.achieved >= base.achieved and r.missing + len(r.wrong) <= base.missing + len(base.wrong):
            additional += 1  # the plan does as well without it
    return Fidelity(base.missing, additional, len(base.wrong), affordance, len(steps), len(gt))
