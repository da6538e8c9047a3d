"""The training rows a planner gets wrong: the GRPO pool.

A prompt whose sampled plans all earn the same reward gives GRPO no gradient, and a planner that already plans a
row right mostly samples that plan again. So a GRPO pool is filtered by difficulty: the planner plans each
candidate row (in batches, as the harness does), the plan is simulated at type level against the row's goal,
and the rows whose plan fails are kept.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

from tqdm import tqdm

from graphthink.datasets.rows import Row
from graphthink.eval.planners import run_planner_many
from graphthink.simulate import simulate
from gtdomain.ir import Domain


def failed_rows(domain: Domain, rows: Sequence[Row], planner: Any, batch_size: int = 48,
                progress: bool = True) -> Iterator[Row]:
    """The rows of `rows` whose plan by `planner` does not reach the row's goal (in order)."""
    bar = tqdm(total=len(rows), desc="plan candidates", unit="task", disable=not progress)
    failed = 0
    for start in range(0, len(rows), batch_size):
        chunk = rows[start:start + batch_size]
        for row, (steps, _res, _s) in zip(chunk, run_planner_many(planner, chunk), strict=True):
            if not simulate(domain, row.env_objects, steps, row.goal_atoms(), extra=row.initial_atoms()).success:
                failed += 1
                yield row
        bar.update(len(chunk))
        bar.set_postfix(failed=failed)
    bar.close()
