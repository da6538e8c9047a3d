"""Closed-loop ablations in the harness: every planner's plan runs through the loop (graphthink.loop) under
each named ablation (graphthink.ablations.ABLATIONS); SR, GC, replans and low-level steps per ablation."""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from tqdm import tqdm

from graphthink.datasets.rows import Row
from graphthink.eval.judge import Judgement, mean
from graphthink.plan import Step
from gtdomain.ir import Domain


@dataclass(frozen=True)
class LoopRun:
    """One task's closed-loop outcome (from the loop's Trace)."""

    id: str
    success: bool
    gc: float
    replans: int
    steps: int
    reason: str
    decisions: dict[str, int] = field(default_factory=dict)  # "source:verdict" -> count (who made each call)

    def to_json(self) -> dict:
        return asdict(self)


def run_ablation(domain: Domain, rows: Sequence[Row], judgements: Sequence[Judgement], name: str,
                 backend: Any = None, progress: bool = True, label: str = "", batch_size: int = 1) -> list[LoopRun]:
    """Each row's planned steps (from its judgement) as the loop's initial plan under ablation `name`;
    `backend` is the replanner's generator (None: the rule-based replanner). With a generator and `batch_size`
    > 1, that many episodes run side by side and their replanner requests share batched generations
    (graphthink.replanning.batching)."""
    from graphthink.replanning.batching import run_lockstep
    from graphthink.replanning.episodes import closed_loop_row

    pairs = list(zip(rows, judgements, strict=True))
    bar = tqdm(total=len(pairs), desc=f"loop {label} {name}".replace("  ", " "), unit="task", disable=not progress)

    def job(row: Row, j: Judgement):
        plan = tuple(s for s in (Step.parse(p) for p in j.plan) if s is not None)
        return lambda gen: closed_loop_row(domain, row, plan=plan, ablation=name, backend=gen)

    jobs = [job(row, j) for row, j in pairs]
    if backend is not None and batch_size > 1:
        traces = run_lockstep(jobs, backend, batch_size, on_done=bar.update)
    else:
        traces = []
        for run in jobs:
            traces.append(run(backend))
            bar.update()
    bar.close()
    return [LoopRun(row.id, bool(t.success), float(t.gc), int(t.replans), int(t.steps), t.reason, _decisions(t))
            for (row, _), t in zip(pairs, traces, strict=True)]


def _decisions(trace) -> dict[str, int]:
    calls = Counter(f"{d['source']}:{d['verdict']}" for d in (s.decision for s in trace.subtasks) if d)
    return dict(sorted(calls.items()))


def summarize_loop(items: Sequence[LoopRun]) -> dict[str, float]:
    """SR, GC (rates in [0, 1]), mean replans and mean low-level steps over tasks; the replanner's decisions
    by source and verdict, summed over tasks."""
    calls = Counter()
    for r in items:
        calls.update(r.decisions)
    return {"n": len(items), "sr": mean([r.success for r in items]), "gc": mean([r.gc for r in items]),
            "replans": mean([r.replans for r in items]), "steps": mean([r.steps for r in items]),
            "decisions": dict(sorted(calls.items()))}


def ablation_results(loops: Mapping[str, Mapping[str, Sequence[LoopRun]]], replanner: str) -> dict:
    """results.json's "ablations" part: planner -> ablation -> summary and per-task runs."""
    return {"replanner": replanner,
            "planners": {p: {a: {"summary": summarize_loop(rs), "tasks": [r.to_json() for r in rs]}
                             for a, rs in by_ab.items()} for p, by_ab in loops.items()}}
