"""Per-task judgement of a plan: graph verification, GT match, execution (SR, GC) and step-level fidelity.

Fidelity follows the Embodied Agent Interface's runtime error taxonomy (missing step, additional step, wrong
order/transfer, affordance), measured by replaying the plan in the domain's type-level semantics with repair
(a missing precondition is counted once, then assumed, so one mistake does not cascade). Exact definitions:
docs/eval.md.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass

from compiler.ir import Domain
from graphthink.datasets.rows import Row
from graphthink.datasets.world_check import run_in_semantics, run_in_world
from graphthink.plan import Step
from graphthink.search import GoalAtom
from graphthink.semantics import (
    Binding,
    EnvObjects,
    State,
    apply,
    bind,
    canonical,
    class_members,
    initial_state,
    instance_atoms,
    unmet,
)

Affords = Callable[[Step], bool]


def graph_ok(domain: Domain, steps: Sequence[Step], env_objects: EnvObjects) -> bool:
    """The paper's graph verification V_node * V_edge (as graphthink.planner.verify): every step a subtask
    with the right arity and objects of its parameters' meta-classes present; the first step a start
    subtask; every consecutive pair an edge of the task graph. An empty plan fails."""
    if not steps:
        return False
    for s in steps:
        b = bind(domain, s)
        if isinstance(b, str) or not _objects_present(domain, b, env_objects):
            return False
    if steps[0].action not in domain.start_subtasks:
        return False
    return all((a.action, b.action) in domain.edge_set for a, b in itertools.pairwise(steps))


def _objects_present(domain: Domain, b: Binding, env_objects: EnvObjects) -> bool:
    return all(b.values[p.name] in class_members(domain, env_objects, p.classes) for p in b.subtask.params)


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
    bindings = [bind(domain, s) for s in steps]
    adds = [frozenset(lit.ground(b.values) for lit in b.subtask.post if lit.positive)
            if not isinstance(b, str) else frozenset() for b in bindings]
    counts = initial_state(domain, env_objects, instance_atoms((g.atom, g.count, g.positive) for g in goal)).counts()
    missing, wrong = 0, set()
    prev = None
    for i, b in enumerate(bindings):
        if isinstance(b, str):
            continue
        if prev is not None and (prev, b.subtask.name) not in domain.edge_set:
            wrong.add(i)
        prev = b.subtask.name
        here = State.of(counts)
        for lit in unmet(here, b.subtask.pre, b.values):
            atom = lit.ground(b.values)
            if lit.positive and any(_fixes(here, bindings[j], atom) for j in range(i + 1, len(steps))
                                    if atom in adds[j]):
                wrong.add(i)  # a later step would establish it here: the steps are in the wrong order
            else:
                missing += 1  # nothing in the plan establishes it: a step is missing
            counts[atom] = lit.count if lit.positive else 0  # repair, so the error is counted once
        counts = apply(State.of(counts), b).counts()
    achieved = 0
    for g in goal:
        have = counts.get(g.atom, 0)
        got = min(have, g.count) if g.positive else int(have == 0)
        achieved += got
        missing += (g.count if g.positive else 1) - got
    return _Replay(missing, frozenset(wrong), achieved)


def _fixes(state: State, b: Binding | str, atom: tuple[str, ...]) -> bool:
    """Would step `b`, moved to this point, run and establish `atom`?"""
    return not isinstance(b, str) and not unmet(state, b.subtask.pre, b.values) and apply(state, b).holds(atom)


def fidelity(domain: Domain, env_objects: EnvObjects, steps: Sequence[Step], gt: Sequence[Step],
             goal: Sequence[GoalAtom], affords: Affords | None = None) -> Fidelity:
    """Missing, additional, wrong-transfer and affordance errors of a plan (definitions in docs/eval.md)."""
    steps = [canonical(domain, s) for s in steps]
    affordance = 0
    for s in steps:
        b = bind(domain, s)
        if (isinstance(b, str) or not _objects_present(domain, b, env_objects)
                or (affords is not None and not affords(s))):
            affordance += 1
    base = _replay(domain, env_objects, steps, goal)
    additional = 0
    for i in range(len(steps)):
        r = _replay(domain, env_objects, steps[:i] + steps[i + 1:], goal)
        if r.achieved >= base.achieved and r.missing + len(r.wrong) <= base.missing + len(base.wrong):
            additional += 1  # the plan does as well without it
    return Fidelity(base.missing, additional, len(base.wrong), affordance, len(steps), len(gt))


@dataclass(frozen=True)
class Judgement:
    """One planned task. `success` is the paper's planner success; `sr`/`gc` come from execution."""

    id: str
    task_type: str
    horizon: int
    plan: tuple[str, ...]
    graph_ok: bool
    gt_match: bool
    executed_in: str  # "world" | "semantics" (the world lacks the plan's low-level actions)
    sr: bool
    gc: float
    success: bool
    judged_by: str  # "graph" (failed verification) | "gt" (equals GT) | "execution"
    msr: float
    asr: float
    wtr: float
    aer: float
    seconds: float
    iterations: int
    message: str = ""

    def to_json(self) -> dict:
        return asdict(self)


def judge(domain: Domain, row: Row, steps: Sequence[Step], seconds: float = 0.0, iterations: int = 0,
          affords: Affords | None = None) -> Judgement:
    gt = row.plan_steps()
    goal = row.goal_atoms()
    g_ok = graph_ok(domain, steps, row.env_objects)
    match = [canonical(domain, s) for s in steps] == [canonical(domain, s) for s in gt]
    task = domain.task_by_name[row.task_type]
    bound = [s for s in steps if not isinstance(bind(domain, s), str)]
    world = run_in_world(domain, row.floor_plan, row.seed, bound, task, row.task_args) if len(bound) == len(
        steps) else None
    if world is not None and world.supported:
        executed, sr, gc, msg = "world", world.success, world.gc, world.message
    else:
        sem = run_in_semantics(domain, row.env_objects, steps, goal)
        units = sum(g.count for g in goal) or 1
        executed, sr = "semantics", sem.success
        gc = 1.0 - sum(int(t.rsplit(" * ", 1)[1]) if " * " in t else 1 for t in sem.unmet_goal) / units
        msg = "" if sem.success else (f"step {sem.first_failure + 1} cannot run" if sem.first_failure >= 0
                                      else "goal not reached: " + ", ".join(sem.unmet_goal))
    success, by = (False, "graph") if not g_ok else (True, "gt") if match else (sr, "execution")
    f = fidelity(domain, row.env_objects, steps, gt, goal, affords)
    return Judgement(row.id, row.task_type, row.horizon, tuple(s.text() for s in steps), g_ok, match, executed, sr,
                     gc, success, by, f.msr, f.asr, f.wtr, f.aer, seconds, iterations, msg)


def mean(values: Sequence[float]) -> float:
    return sum(values) / len(values) if values else 0.0


def summarize(items: Sequence[Judgement]) -> dict[str, float]:
    """Averages over tasks (rates in [0, 1]; seconds per plan)."""
    return {
        "n": len(items),
        "accuracy": mean([j.success for j in items]),
        "sr": mean([j.sr for j in items]),
        "gc": mean([j.gc for j in items]),
        "gpr": mean([j.graph_ok for j in items]),
        "gt_match": mean([j.gt_match for j in items]),
        "msr": mean([j.msr for j in items]),
        "asr": mean([j.asr for j in items]),
        "wtr": mean([j.wtr for j in items]),
        "aer": mean([j.aer for j in items]),
        "seconds": mean([j.seconds for j in items]),
    }


def group(items: Sequence[Judgement], key: Callable[[Judgement], object]) -> Mapping[object, list[Judgement]]:
    out: dict[object, list[Judgement]] = {}
    for j in items:
        out.setdefault(key(j), []).append(j)
    return dict(sorted(out.items(), key=lambda kv: str(kv[0]).zfill(8)))
