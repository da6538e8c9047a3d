"""The symbolic ALFRED / AI2-THOR world (see docs/world.md).

API (stable):
    world = AlfredWorld.from_floor_plan("FloorPlan1", seed=0, noise=None)   # ~1 ms
    world.env_objects()            -> {"obj": [...], "rec": [...], "mov": [...], "spec": [...], "fixture": [...]}
    world.counts()                 -> {"Apple": 2, ...}  present instances per object type
    world.kind("Apple")            -> "object" | "receptacle" | "device" | None (not in the scene)
    world.instances("Apple")       -> ["Apple|1", "Apple|2"]
    world.observe()                -> Observation (partial: this location, open containers only; noisy if asked)
    world.step(Action("PickupObject", "Apple|1")) -> Feedback(ok, message, error, cost, changes, ...)
    world.check_goal(task, {"o": "Apple", "r": "CounterTop"}) -> GoalReport(success, gc, conditions, assignment)
    world.check_literals(literals, values) -> GoalReport   # any goal literals (composed tasks)
    world.copy()                   -> an independent copy (cheap)
    floor_plans()                  -> the 120 floor plan names; classes() -> ALFRED's class lists/affordances
Error kinds of a failed action: precondition, affordance, not_visible, hallucination, invalid.
"""

from graphthink.envs.alfred.data import Classes, classes, floor_plan, floor_plans
from graphthink.envs.alfred.types import (
    ACTIONS,
    AFFORDANCE,
    ERROR_KINDS,
    HALLUCINATION,
    INVALID,
    NOT_VISIBLE,
    PRECONDITION,
    Action,
    ConditionResult,
    Feedback,
    GoalReport,
    Observation,
    Seen,
)
from graphthink.envs.alfred.world import AlfredWorld, PerceptionNoise

__all__ = [
    "ACTIONS", "AFFORDANCE", "ERROR_KINDS", "HALLUCINATION", "INVALID", "NOT_VISIBLE", "PRECONDITION",
    "Action", "AlfredWorld", "Classes", "ConditionResult", "Feedback", "GoalReport", "Observation",
    "PerceptionNoise", "Seen", "classes", "floor_plan", "floor_plans",
]
