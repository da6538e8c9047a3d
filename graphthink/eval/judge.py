"""The one judge of planner success, used by every evaluation entry point (`graphthink eval`,
`python -m graphthink.planner.evaluate`, `python -m graphthink.training.evaluate`).

The paper's procedure with a deterministic last stage: the plan must pass graph verification (parsed, node +
edge, on the simulate() trace); then it succeeds if it equals the GT plan (defaults written out) or, in place of
the paper's LLM judge, if every step runs and the task's goal holds in the domain's type-level semantics and,
where the ALFRED world can execute the plan, in the world too. SR and GC are the execution's own figures (the
world's where it ran the plan, else the simulator's); `success` is the planner's.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from enum import Enum

from graphthink.datasets.rows import Row
from graphthink.datasets.world_check import run_in_world
from graphthink.eval.metrics import Affords, fidelity
from graphthink.plan import Step
from graphthink.semantics import canonical
from graphthink.simulate import GoalAtom, Trace, simulate, task_goal
from gtdomain.ir import Domain


class JudgedBy(str, Enum):
    GRAPH = "graph"  # failed graph verification
    GT = "gt"  # equals the GT plan
    EXECUTION = "execution"  # executed: type level, and in the world where it can run


class ExecutedIn(str, Enum):
    WORLD = "world"
    SEMANTICS = "semantics"  # the world lacks the plan's low-level actions, or the task has no world


@dataclass(frozen=True)
class Task:
    """What success means for one dataset row: its scene, GT plan, goal and (if any) its ALFRED world."""

    id: str
    task_type: str
    horizon: int
    env_objects: Mapping[str, Sequence[str]]
    gt: tuple[Step, ...]
    goal: tuple[GoalAtom, ...]
    task_args: Mapping[str, str]
    floor_plan: str | None = None
    seed: int | None = None

    @classmethod
    def of(cls, domain: Domain, row: Row | Mapping) -> Task:
        """From a dataset Row, or a row dict (`goal` defaults to the task type's goal under `task_args`;
        without `floor_plan` there is no world to execute in)."""
        d = row.model_dump() if isinstance(row, Row) else dict(row)
        args = d.get("task_args", {})
        goal = (tuple(GoalAtom.from_json(g) for g in d["goal"]) if d.get("goal") is not None
                else task_goal(domain, d["task_type"], args))
        gt = tuple(Step.parse(s) or Step(s) for s in d["gt_plan"])
        return cls(str(d.get("id", "")), d["task_type"], int(d.get("horizon") or len(gt)), d["env_objects"], gt,
                   goal, args, d.get("floor_plan"), d.get("seed"))


@dataclass(frozen=True)
class Judgement:
    """One planned task. `success` is the paper's planner success; `sr`/`gc` come from execution."""

    id: str
    task_type: str
    horizon: int
    plan: tuple[str, ...]
    graph_ok: bool
    gt_match: bool
    executed_in: ExecutedIn
    sr: bool
    gc: float
    success: bool
    judged_by: JudgedBy
    msr: float
    asr: float
    wtr: float
    aer: float
    seconds: float
    iterations: int
    message: str = ""

    def to_json(self) -> dict:
        return {k: v.value if isinstance(v, Enum) else v for k, v in asdict(self).items()}

    @classmethod
    def from_json(cls, d: Mapping) -> Judgement:
        """From `to_json` output (keys beyond the fields, such as a record's own, are ignored)."""
        values = {f.name: d[f.name] for f in fields(cls) if f.name in d}
        return cls(**{**values, "plan": tuple(values["plan"]), "executed_in": ExecutedIn(values["executed_in"]),
                      "judged_by": JudgedBy(values["judged_by"])})


def _message(trace: Trace) -> str:
    bad = trace.first_failure
    if bad is not None:
        return f"step {bad.index + 1} cannot run ({bad.status.value})"
    if trace.goal is not None and not trace.goal.holds:
        return "goal not reached: " + ", ".join(g.text() for g in trace.goal.unmet)
    return ""


def judge(domain: Domain, row: Row | Mapping, steps: Sequence[Step], seconds: float = 0.0, iterations: int = 0,
          affords: Affords | None = None, parse_ok: bool = True) -> Judgement:
    """Judge a plan for a row (see the module doc); `parse_ok=False` marks an output that broke the format."""
    task = Task.of(domain, row)
    trace = simulate(domain, task.env_objects, steps, task.goal)
    g_ok = parse_ok and trace.graph_ok
    match = g_ok and [canonical(domain, s) for s in steps] == [canonical(domain, s) for s in task.gt]
    world = None
    if task.floor_plan is not None and task.seed is not None and all(r.bound.ok for r in trace.steps):
        world = run_in_world(domain, task.floor_plan, task.seed, steps, domain.task_by_name[task.task_type],
                             task.task_args)
    if world is not None and world.supported:
        executed, sr, gc, msg = ExecutedIn.WORLD, world.success, world.gc, world.message
    else:
        gc = trace.goal.gc if trace.goal is not None else 0.0
        executed, sr, msg = ExecutedIn.SEMANTICS, trace.success, _message(trace)
    success, by = ((False, JudgedBy.GRAPH) if not g_ok else (True, JudgedBy.GT) if match
                   else (trace.success and sr, JudgedBy.EXECUTION))
    f = fidelity(domain, task.env_objects, steps, task.gt, task.goal, affords)
    return Judgement(task.id, task.task_type, task.horizon, tuple(s.text() for s in steps), g_ok, match, executed,
                     sr, gc, success, by, f.msr, f.asr, f.wtr, f.aer, seconds, iterations, msg)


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
