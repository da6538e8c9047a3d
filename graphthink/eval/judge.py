"""The one judge of planner success, used by every evaluation entry point (`graphthink eval` for ALFRED and
VirtualHome, `python -m graphthink.planner.evaluate`, `python -m graphthink.training.evaluate`,
`python -m graphthink.envs.virtualhome`).

The paper's procedure with a deterministic last stage: the plan must pass graph verification; then it succeeds
if it equals the GT plan (defaults written out) or, in place of the paper's LLM judge, if executing it reaches
the task's goal. What executes a plan is the task's environment (`JudgedTask.run`): for an ALFRED row the
domain's type-level semantics (the simulate() trace, which is also the graph verification) and, where the ALFRED
world can execute the plan, the world too; for a VirtualHome task the evolving-graph simulator, which is its only
check (no type-level graph stage beyond a non-empty plan, and no GT-plan stage: as in EAI, execution decides).
SR and GC are the execution's own figures; `success` is the planner's.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields
from enum import Enum
from typing import Protocol

from graphthink.datasets.rows import Row
from graphthink.datasets.virtualhome import VHTask
from graphthink.datasets.world_check import run_in_world
from graphthink.eval.metrics import Affords, Fidelity, fidelity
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
    SIMULATOR = "simulator"  # VirtualHome's evolving-graph simulator
    NOTHING = "nothing"  # the planner made no plan


@dataclass(frozen=True)
class Run:
    """What an environment found executing a plan. `success`: every step ran and the goal holds by every check
    the environment makes; `sr`/`gc`: its own goal check. `error` is "" or the first error's category."""

    graph_ok: bool
    executed_in: ExecutedIn
    executable: bool
    sr: bool
    success: bool
    gc: float
    message: str = ""
    error: str = ""
    unmet: tuple[str, ...] = ()
    script: tuple[str, ...] = ()  # the low-level actions executed (VirtualHome script lines)
    additional_steps: int = 0  # steps whose effect already held (EAI: additional step; execution goes on)
    class_success: bool = False  # the goal holds for some one-to-one choice of same-class instances

    @classmethod
    def no_plan(cls, error: str) -> Run:
        """The planner made no plan, and `error` ("category: message") says why."""
        category, _, message = error.partition(": ")
        return cls(False, ExecutedIn.NOTHING, False, False, False, 0.0, message, category)


class JudgedTask(Protocol):
    """One task as the judge sees it, in the environment that executes its plans."""

    id: str
    task_type: str  # VirtualHome: the task family
    horizon: int
    gt: tuple[Step, ...] | None  # None: no GT-plan stage (execution alone decides)

    def run(self, steps: Sequence[Step]) -> Run: ...

    def fidelity(self, steps: Sequence[Step], affords: Affords | None) -> Fidelity | None: ...


def _message(trace: Trace) -> str:
    bad = trace.first_failure
    if bad is not None:
        return f"step {bad.index + 1} cannot run ({bad.status.value})"
    if trace.goal is not None and not trace.goal.holds:
        return "goal not reached: " + ", ".join(g.text() for g in trace.goal.unmet)
    return ""


@dataclass(frozen=True)
class Task:
    """An ALFRED dataset row as a JudgedTask: its scene, GT plan, goal and (if any) its ALFRED world."""

    domain: Domain = field(repr=False, compare=False)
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
        return cls(domain, str(d.get("id", "")), d["task_type"], int(d.get("horizon") or len(gt)), d["env_objects"],
                   gt, goal, args, d.get("floor_plan"), d.get("seed"))

    def run(self, steps: Sequence[Step]) -> Run:
        """The simulate() trace (graph verification, type-level execution), then the world where it can run."""
        trace = simulate(self.domain, self.env_objects, steps, self.goal)
        world = None
        if self.floor_plan is not None and self.seed is not None and all(r.bound.ok for r in trace.steps):
            world = run_in_world(self.domain, self.floor_plan, self.seed, steps,
                                 self.domain.task_by_name[self.task_type], self.task_args)
        if world is not None and world.supported:
            executed, sr, gc, msg = ExecutedIn.WORLD, world.success, world.gc, world.message
        else:
            gc = trace.goal.gc if trace.goal is not None else 0.0
            executed, sr, msg = ExecutedIn.SEMANTICS, trace.success, _message(trace)
        bad = trace.first_failure
        success = trace.success and sr
        # ALFRED's goals name object types: the class level is the instance level
        return Run(trace.graph_ok, executed, trace.executable, sr, success, gc, msg,
                   bad.status.value if bad is not None else "",
                   tuple(g.text() for g in trace.goal.unmet) if trace.goal is not None else (),
                   class_success=success)

    def fidelity(self, steps: Sequence[Step], affords: Affords | None) -> Fidelity:
        return fidelity(self.domain, self.env_objects, steps, self.gt, self.goal, affords)


@dataclass(frozen=True)
class Judgement:
    """One planned task. `success` is the paper's planner success; `sr`/`gc` come from execution; the fidelity
    rates (msr, asr, wtr, aer) are None where the environment does not measure them (VirtualHome reports EAI's
    error categories instead)."""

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
    msr: float | None
    asr: float | None
    wtr: float | None
    aer: float | None
    seconds: float
    iterations: int
    message: str = ""
    executable: bool = False
    error: str = ""
    unmet: tuple[str, ...] = ()
    script: tuple[str, ...] = ()
    additional_steps: int = 0
    class_success: bool = False

    def to_json(self) -> dict:
        return {k: v.value if isinstance(v, Enum) else v for k, v in asdict(self).items()}

    @classmethod
    def from_json(cls, d: Mapping) -> Judgement:
        """From `to_json` output (keys beyond the fields, such as a record's own, are ignored)."""
        values = {f.name: d[f.name] for f in fields(cls) if f.name in d}
        return cls(**{**values, **{k: tuple(values[k]) for k in ("plan", "unmet", "script") if k in values},
                      "executed_in": ExecutedIn(values["executed_in"]), "judged_by": JudgedBy(values["judged_by"])})


def as_task(domain: Domain, task: Row | Mapping | VHTask | JudgedTask) -> JudgedTask:
    """A dataset row or VirtualHome task as the JudgedTask of its environment (a JudgedTask as it is)."""
    if isinstance(task, VHTask):
        from graphthink.envs.virtualhome.evaluate import VirtualHomeTask

        return VirtualHomeTask(domain, task)
    if isinstance(task, Row | Mapping):
        return Task.of(domain, task)
    return task


def record(task_id: str, task_type: str, horizon: int, plan: Sequence[str], run: Run, graph_ok: bool,
           gt_match: bool = False, fid: Fidelity | None = None, seconds: float = 0.0,
           iterations: int = 0) -> Judgement:
    """The judgement of an executed plan (or a VirtualHome GT program): the success rule (graph verification,
    then the GT plan, else the execution) applied to what the stages found."""
    success, by = ((False, JudgedBy.GRAPH) if not graph_ok else (True, JudgedBy.GT) if gt_match
                   else (run.success, JudgedBy.EXECUTION))
    rates = (fid.msr, fid.asr, fid.wtr, fid.aer) if fid is not None else (None, None, None, None)
    return Judgement(task_id, task_type, horizon, tuple(plan), graph_ok, gt_match, run.executed_in,
                     run.sr, run.gc, success, by, *rates, seconds, iterations, run.message, run.executable,
                     run.error, run.unmet, run.script, run.additional_steps, run.class_success)


def judge(domain: Domain, task: Row | Mapping | VHTask | JudgedTask, steps: Sequence[Step], seconds: float = 0.0,
          iterations: int = 0, affords: Affords | None = None, parse_ok: bool = True, error: str = "") -> Judgement:
    """Judge a plan for a task of either environment (see the module doc); `parse_ok=False` marks an output that
    broke the format; `error` ("category: message", e.g. "unsupported: ...") says why the planner made no plan."""
    t = as_task(domain, task)
    run = Run.no_plan(error) if error and not steps else t.run(steps)
    g_ok = parse_ok and run.graph_ok
    match = g_ok and t.gt is not None and [canonical(domain, s) for s in steps] == [canonical(domain, s)
                                                                                    for s in t.gt]
    return record(t.id, t.task_type, t.horizon, [s.text() for s in steps], run, g_ok, match,
                  t.fidelity(steps, affords), seconds, iterations)


def mean(values: Sequence[float]) -> float:
    return sum(values) / len(values) if values else 0.0


def _mean(values: Sequence[float | None]) -> float | None:
    """The mean of the measured values (None where none was measured)."""
    known = [v for v in values if v is not None]
    return mean(known) if known else None


def quantile(values: Sequence[float], q: float) -> float:
    """Linear-interpolation quantile of sorted `values` (0 for none)."""
    if not values:
        return 0.0
    pos = q * (len(values) - 1)
    lo = int(pos)
    hi = min(lo + 1, len(values) - 1)
    return values[lo] + (values[hi] - values[lo]) * (pos - lo)


def summarize(items: Sequence[Judgement]) -> dict:
    """Over tasks of either environment: rates in [0, 1], seconds per plan (mean, and the latency's median and
    p90), and per error category the rate of tasks it stopped (an additional step, which does not stop
    execution, counts for tasks without another error); fidelity rates are None where unmeasured."""
    n = len(items)
    errors = Counter(j.error for j in items if j.error)
    extra = sum(1 for j in items if j.additional_steps and not j.error)
    if extra:
        errors["additional_step"] += extra
    seconds = sorted(j.seconds for j in items)
    return {
        "tasks": n,
        "accuracy": mean([j.success for j in items]),
        "sr": mean([j.sr for j in items]),
        "gc": mean([j.gc for j in items]),
        "gpr": mean([j.graph_ok for j in items]),
        "gt_match": mean([j.gt_match for j in items]),
        "executable": mean([j.executable for j in items]),
        "class_success": mean([j.class_success for j in items]),
        "msr": _mean([j.msr for j in items]),
        "asr": _mean([j.asr for j in items]),
        "wtr": _mean([j.wtr for j in items]),
        "aer": _mean([j.aer for j in items]),
        "seconds": mean(seconds),
        "latency_s": {"median": quantile(seconds, 0.5), "p90": quantile(seconds, 0.9)},
        "errors": {c: k / n for c, k in sorted(errors.items())},
    }


def group(items: Sequence[Judgement], key: Callable[[Judgement], object]) -> Mapping[object, list[Judgement]]:
    out: dict[object, list[Judgement]] = {}
    for j in items:
        out.setdefault(key(j), []).append(j)
    return dict(sorted(out.items(), key=lambda kv: str(kv[0]).zfill(8)))
