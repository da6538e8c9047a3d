"""Closed-loop configurations: the full system and the paper's ablations (Table tab:ablation_GraphThink).

Light on purpose (no world or model imports): `graphthink run`/`eval` build their option lists from it.
"""

from __future__ import annotations

from dataclasses import dataclass

MAX_SUBTASKS = 40


@dataclass(frozen=True)
class LoopConfig:
    replan_low: bool = True  # low-level error trigger
    replan_high: bool = True  # subtask-completion trigger
    executor_memory: bool = True  # the memory-aware low-level policy (paper 3.2)
    search_closed: bool = False  # may the low-level search open closed containers by itself
    max_subtasks: int = MAX_SUBTASKS
    step_budget: int = 600
    max_nodes: int = 20


ABLATIONS: dict[str, LoopConfig] = {
    "full": LoopConfig(),
    "no_replan": LoopConfig(replan_low=False, replan_high=False),
    "no_replan_low": LoopConfig(replan_low=False),
    "no_replan_high": LoopConfig(replan_high=False),
    "no_memory": LoopConfig(executor_memory=False),
}


def ablation(name: str) -> LoopConfig:
    """The loop configuration of a named ablation (see ABLATIONS); ValueError names the known ones."""
    if name not in ABLATIONS:
        raise ValueError(f"unknown ablation '{name}' (known: {', '.join(ABLATIONS)})")
    return ABLATIONS[name]
