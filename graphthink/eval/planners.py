"""Planners the harness can evaluate: the oracle (GT), the task-graph search baseline, the LLM planner.

Any object with `plan(instruction, env_objects) -> result` works, where the result has the fields of
graphthink.planner.PlanResult: plan (list[Step]), valid, errors, iterations, seconds. Planners that may use
the dataset row (the oracle; the search baseline, which is given the task's goal literals) also implement
`plan_task(row)`; the harness prefers it.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from graphthink.datasets.rows import Row
from graphthink.plan import Step
from graphthink.search import astar_plan, beam_plan, make_problem
from gtdomain.ir import Domain

PLANNERS = ("oracle", "search", "llm")


@dataclass(frozen=True)
class PlanResult:
    """The fields the harness reads (the LLM planner's graphthink.planner.PlanResult has the same)."""

    plan: list[Step]
    valid: bool = True
    errors: list[Any] = field(default_factory=list)
    iterations: int = 1
    seconds: float = 0.0


@runtime_checkable
class Planner(Protocol):
    def plan(self, instruction: str, env_objects: Mapping[str, Iterable[str]]) -> Any: ...


@runtime_checkable
class TaskPlanner(Protocol):
    def plan_task(self, row: Row) -> Any: ...


class OraclePlanner:
    """Returns the row's GT plan (the upper bound; checks datasets and the harness itself)."""

    name = "oracle"

    def plan_task(self, row: Row) -> PlanResult:
        t0 = time.perf_counter()
        steps = row.plan_steps()
        return PlanResult(steps, True, [], 0, time.perf_counter() - t0)

    def plan(self, instruction: str, env_objects: Mapping[str, Iterable[str]]) -> PlanResult:
        raise NotImplementedError("the oracle needs the dataset row (plan_task)")


class SearchPlanner:
    """The task-graph search baseline (paper Appendix C): stepwise expansion over the task graph from the
    task's goal literals, knowing only the domain's preconditions/effects and the scene's objects (no
    affordance knowledge). `mode`: "beam" (width `width`; 1 = greedy) or "astar" (optimal). A failed beam search returns
    its best partial plan."""

    def __init__(self, domain: Domain, mode: str = "beam", width: int = 4, max_depth: int = 20):
        if mode not in ("beam", "astar"):
            raise ValueError(f"search mode must be beam or astar, not '{mode}'")
        self.domain, self.mode, self.width, self.max_depth = domain, mode, width, max_depth
        self.name = f"search-{mode}" + (f"{width}" if mode == "beam" else "")

    def plan_task(self, row: Row) -> PlanResult:
        t0 = time.perf_counter()
        problem = make_problem(self.domain, row.env_objects, row.goal_atoms())
        res = (beam_plan(problem, self.width, self.max_depth) if self.mode == "beam"
               else astar_plan(problem, self.max_depth))
        plan = list(res.plan if res.plan is not None else res.partial)
        errors = [] if res.found else [f"no plan within {self.max_depth} steps ({res.expanded} states expanded)"]
        return PlanResult(plan, res.found, errors, res.expanded, time.perf_counter() - t0)

    def plan(self, instruction: str, env_objects: Mapping[str, Iterable[str]]) -> PlanResult:
        raise NotImplementedError("the search baseline plans from the task's goal (plan_task)")


def make_planner(name: str, domain: Domain, **opts: Any) -> Any:
    """`oracle`, `search` (opts: mode, width) or `llm` (opts: backend, model, strategy, constrained, verify,
    max_iterations; graphthink.planner is imported only here)."""
    if name == "oracle":
        return OraclePlanner()
    if name == "search":
        return SearchPlanner(domain, mode=opts.get("mode", "beam"), width=int(opts.get("width", 4)))
    if name == "llm":
        from graphthink.models import card_count, default_strategy, retrieval_rows
        from graphthink.planner import Planner as LLMPlanner
        from graphthink.planner import make_backend

        backend = make_backend(opts.get("backend"), opts.get("model"), threads=opts.get("threads"),
                               dtype=opts.get("dtype"))
        strategy = opts.get("strategy") or default_strategy(opts.get("model"))
        state_aware = bool(opts.get("state_aware", False))
        examples, k = retrieval_rows(opts.get("model")), card_count(opts.get("model"), "examples_k", 3)
        planner = LLMPlanner(domain, backend, strategy=strategy, constrained=bool(opts.get("constrained", False)),
                             verify=bool(opts.get("verify", True)), max_iterations=int(opts.get("max_iterations", 3)),
                             state_aware=state_aware, examples=examples, k=k)
        mode = "-state" if state_aware else "-constrained" if opts.get("constrained") else ""
        planner.name = f"llm-{strategy}{mode}"
        return planner
    raise ValueError(f"unknown planner '{name}' (choose from: {', '.join(PLANNERS)})")


def _steps(res: Any) -> list[Step]:
    steps = []
    for s in getattr(res, "plan", []) or []:
        step = s if isinstance(s, Step) else Step.parse(str(s))
        if step is not None:
            steps.append(step)
    return steps


def run_planner(planner: Any, row: Row) -> tuple[list[Step], Any, float]:
    """(steps, raw result, seconds) for one row; step strings are parsed, unparsable ones dropped."""
    return run_planner_many(planner, [row])[0]


def run_planner_many(planner: Any, rows: Sequence[Row]) -> list[tuple[list[Step], Any, float]]:
    """run_planner for several rows; an LLM planner plans them in one batch (`plan_many`)."""
    if hasattr(planner, "plan_many") and (len(rows) > 1 or any(r.initial for r in rows)):  # rows' extra state
        t0 = time.perf_counter()
        results = planner.plan_many([(r.instruction, r.env_objects) for r in rows], batch_size=len(rows),
                                    extra_states=[r.initial_atoms() for r in rows])
        share = (time.perf_counter() - t0) / len(rows)
        return [(_steps(res), res, share) for res in results]
    out = []
    for row in rows:
        t0 = time.perf_counter()
        res = planner.plan_task(row) if isinstance(planner, TaskPlanner) else planner.plan(row.instruction,
                                                                                              row.env_objects)
        wall = time.perf_counter() - t0
        out.append((_steps(res), res, float(getattr(res, "seconds", 0.0) or wall)))
    return out
