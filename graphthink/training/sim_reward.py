"""r_sim: a GRPO reward read from the VirtualHome simulator (`simulator_reward: true` in a training config).

R_inst judges a plan in the domain's type-level semantics. The VirtualHome test tasks are judged in the
evolving-graph simulator: each step grounded to an instance from the scene and the plan alone, the script run, the
task's goal checked on the final graph. r_sim is that judgement on the row's own task: 1.0 when the plan reaches
the goal (at instance or class level, the rule that kept the row's GT plan in the train side), else 0.0. The row's
task is found again from its id (`virtualhome_rows.train_side_task`); a row of another kind scores 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from graphthink.datasets.virtualhome_rows import train_side_task
from graphthink.envs.virtualhome.runner import run_plan
from graphthink.plan import Step, completion_text, parse_completion
from gtdomain.ir import Domain

MAX_CACHED = 50_000


class SimulatorReward:
    """A TRL reward function: f(prompts, completions, row_id=..., **columns) -> list[float]."""

    __name__ = "r_sim"

    def __init__(self, domain: Domain, prefix: str = "", stop: str = ""):
        self.domain, self.prefix, self.stop = domain, prefix, stop
        self._judged: dict[tuple[str, tuple[str, ...]], float] = {}

    def _steps(self, completion: Any) -> list[Step]:
        """The plan as the planner reads the completion (none when the answer breaks the format)."""
        text = self.prefix + completion_text(completion)
        if self.stop and (cut := text.find(self.stop)) >= 0:
            text = text[:cut + len(self.stop)]
        parsed = parse_completion(text)
        return list(parsed.steps) if parsed.ok else []

    def score(self, completion: Any, row_id: str) -> float:
        steps = self._steps(completion)
        key = (row_id, tuple(s.text() for s in steps))
        hit = self._judged.get(key)
        if hit is None:
            task = train_side_task(row_id) if steps else None
            run = run_plan(self.domain, steps, task.init_graph(), task.goal_spec()) if task is not None else None
            hit = 1.0 if run is not None and (run.success or run.class_success) else 0.0
            if len(self._judged) > MAX_CACHED:
                self._judged.clear()
            self._judged[key] = hit
        return hit

    def __call__(self, prompts: Sequence[Any] | None = None, completions: Sequence[Any] = (),
                 row_id: Sequence[str] | None = None, **columns: Any) -> list[float]:
        if row_id is None:
            raise ValueError("r_sim: the dataset needs a 'row_id' column (VirtualHome train-side rows' ids)")
        return [self.score(c, i) for c, i in zip(completions, row_id, strict=True)]

    def __repr__(self) -> str:
        return "<reward r_sim (VirtualHome simulator)>"
