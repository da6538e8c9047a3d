"""Run planners over a dataset and judge every plan (progress bar)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from tqdm import tqdm

from graphthink.datasets.affordances import alfred_affordances
from graphthink.datasets.rows import Row
from graphthink.eval.judge import Judgement, judge
from graphthink.eval.planners import run_planner_many
from gtdomain.ir import Domain


def evaluate(domain: Domain, rows: Sequence[Row], planner: Any, progress: bool = True,
             name: str = "", batch_size: int = 16) -> list[Judgement]:
    """Plan every row with `planner` and judge the plan (affordances: ALFRED + AI2-THOR object properties).
    An LLM planner plans `batch_size` rows per batched generation; each row is charged its share of the time.
    An LLM plan whose chosen output broke the format fails graph verification, as in graphthink.planner.evaluate."""
    affords = alfred_affordances().allowed
    out = []
    bar = tqdm(total=len(rows), desc=f"eval {name or getattr(planner, 'name', 'planner')}", unit="task",
               disable=not progress)
    step = batch_size if hasattr(planner, "plan_many") and batch_size > 1 else 1
    for start in range(0, len(rows), step):
        chunk = rows[start:start + step]
        for row, (steps, res, seconds) in zip(chunk, run_planner_many(planner, chunk), strict=True):
            parse_ok = not any(getattr(e, "kind", None) == "parsing" for e in getattr(res, "errors", ()) or ())
            out.append(judge(domain, row, steps, seconds, int(getattr(res, "iterations", 0) or 0), affords,
                             parse_ok))
        bar.update(len(chunk))
    bar.close()
    return out
