"""VirtualHome on its evolving-graph simulator (virtualhome-eval): environment, grounding, plan execution, goals.

    from graphthink.envs.virtualhome import VirtualHomeEnv, run_plan, Goal
"""

from graphthink.envs.virtualhome.env import Observation, StepResult, VirtualHomeEnv
from graphthink.envs.virtualhome.goals import Goal
from graphthink.envs.virtualhome.runner import ERROR_CATEGORIES, PlanRun, run_plan

__all__ = ["ERROR_CATEGORIES", "Goal", "Observation", "PlanRun", "StepResult", "VirtualHomeEnv", "run_plan"]
