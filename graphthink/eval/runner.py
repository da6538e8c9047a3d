"""Run planners over a dataset and judge every plan (progress bar)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from tqdm import tqdm

from compiler.ir import Domain
from graphthink.datasets.affordances import alfred_affordances
from graphthink.datasets.rows import Row
from graphthink.eval.judge import Judgement, judge
from graphthink.eval.planners import run_planner


def evaluate(domain: Domain, rows: Sequence[Row], planner: Any, progress: bool = True,
             name: str = "") -> list[Judgement]:
    """Plan every row with `planner` and judge the plan (affordances: ALFRED + AI2-THOR object properties); an
    LLM plan whose chosen output broke the format fails graph verification, as in graphthink.planner.evaluate."""
    affords = alfred_affordances().allowed
    out = []
    for row in tqdm(rows, desc=f"eval {name or getattr(planner, 'name', 'planner')}", unit="task",
                    disable=not progress):
        steps, res, seconds = run_planner(planner, row)
        parse_ok = not any(getattr(e, "kind", None) == "parsing" for e in getattr(res, "errors", ()) or ())
        out.append(judge(domain, row, steps, seconds, int(getattr(res, "iterations", 0) or 0), affords, parse_ok))
    return out
