"""Does a plan achieve a task? In the ALFRED world (instance level) and in the domain's semantics (type level)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from graphthink.envs.alfred import ACTIONS, AlfredWorld
from graphthink.executor import ExecutionResult, Executor
from graphthink.plan import Step
from graphthink.semantics import EnvObjects
from graphthink.simulate import GoalAtom, Trace, simulate
from gtdomain.ir import Domain, TaskType


@dataclass(frozen=True)
class WorldCheck:
    """`supported` is False when a subtask expands to low-level actions the world does not implement."""

    supported: bool
    success: bool = False
    gc: float = 0.0
    message: str = ""
    result: ExecutionResult | None = None


def world_supports(domain: Domain, steps: Sequence[Step], target: str = "alfred") -> bool:
    table = domain.translations.get(target, {})
    return all(s.action in table and all(a.action in ACTIONS for a in table[s.action].steps) for s in steps)


def run_in_world(domain: Domain, floor_plan: str, seed: int, steps: Sequence[Step], task: TaskType,
                 args: Mapping[str, str]) -> WorldCheck:
    """Execute the plan through the Executor in a fresh world; success and GC as ALFRED defines them."""
    if not world_supports(domain, [s for s in steps if s.action in domain.subtask_by_name]):
        return WorldCheck(False, message="the world does not implement this plan's low-level actions")
    world = AlfredWorld.from_floor_plan(floor_plan, seed)
    res = Executor(world, domain).run_plan(list(steps), task=task, args=dict(args))
    goal = res.goal if res.goal is not None else world.check_goal(task, dict(args))
    msg = res.events[0].message if res.events else ("" if goal.success else "goal not reached")
    return WorldCheck(True, res.success, goal.gc, msg, res)


def run_in_semantics(domain: Domain, env_objects: EnvObjects, steps: Sequence[Step],
                     goal: Sequence[GoalAtom], extra: Sequence[tuple[str, ...]] = ()) -> Trace:
    """The type-level counterpart of run_in_world: the simulate() trace (`success`: every step runs, goal holds;
    `extra`: atoms the initial state also has, e.g. where the scene's objects stand)."""
    return simulate(domain, env_objects, steps, goal, extra=extra)
