"""Closed-loop ablations in the harness: every planner's plan runs through the loop (graphthink.loop) under
each named ablation (graphthink.ablations.ABLATIONS); SR, GC, replans and low-level steps per ablation."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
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

    def to_json(self) -> dict:
        return asdict(self)


def run_ablation(domain: Domain, rows: Sequence[Row], judgements: Sequence[Judgement], name: str,
                 backend: Any = None, progress: bool = True, label: str = "") -> list[LoopRun]:
    """Each row's planned steps (from its judgement) as the loop's initial plan under ablation `name`;
    `backend` is the replanner's generator (None: the rule-based replanner)."""
    from graphthink.replanning.episodes import closed_loop_row

    out = []
    pairs = list(zip(rows, judgements, strict=True))
    for row, j in tqdm(pairs, desc=f"loop {label} {name}".replace("  ", " "), unit="task", disable=not progress):
        plan = tuple(s for s in (Step.parse(p) for p in j.plan) if s is not None)
        t = closed_loop_row(domain, row, plan=plan, ablation=name, backend=backend)
        out.append(LoopRun(row.id, bool(t.success), float(t.gc), int(t.replans), int(t.steps), t.reason))
    return out


def summarize_loop(items: Sequence[LoopRun]) -> dict[str, float]:
    """SR, GC (rates in [0, 1]), mean replans and mean low-level steps over tasks."""
    return {"n": len(items), "sr": mean([r.success for r in items]), "gc": mean([r.gc for r in items]),
            "replans": mean([r.replans for r in items]), "steps": mean([r.steps for r in items])}


def ablation_results(loops: Mapping[str, Mapping[str, Sequence[LoopRun]]], replanner: str) -> dict:
    """results.json's "ablations" part: planner -> ablation -> summary and per-task runs."""
    return {"replanner": replanner,
            "planners": {p: {a: {"summary": summarize_loop(rs), "tasks": [r.to_json() for r in rs]}
                             for a, rs in by_ab.items()} for p, by_ab in loops.items()}}
