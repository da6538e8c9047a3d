"""VirtualHome's side of the one judge (graphthink.eval.judge): a task whose plans execute in the evolving-graph
simulator, the task's GT program run the same way, and the planner's view of a task.

    judge(domain, task, steps)      # graphthink.eval.judge: a VHTask is judged as a VirtualHomeTask
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from graphthink.datasets.virtualhome import VHTask
from graphthink.envs.virtualhome.env import VirtualHomeEnv
from graphthink.envs.virtualhome.goals import Goal
from graphthink.envs.virtualhome.runner import run_plan
from graphthink.envs.virtualhome.scene import scene_objects, scene_view
from graphthink.eval.judge import ExecutedIn, Judgement, Run, record
from graphthink.eval.metrics import Affords
from graphthink.plan import Step
from gtdomain.ir import Domain


def _gc(goal: Goal, unmet: Sequence[str]) -> float:
    """The share of the goal's conditions (node states, edges, actions) that hold."""
    return 1.0 - len(unmet) / goal.size if goal.size else 1.0


@dataclass(frozen=True)
class VirtualHomeTask:
    """A VHTask as a JudgedTask: plans are grounded and executed in the simulator, then the EAI goal is checked.
    No GT-plan stage (some GT plans reach their goal at class level only) and no fidelity rates."""

    domain: Domain = field(repr=False, compare=False)
    task: VHTask

    @property
    def gt(self) -> None:
        return None

    @property
    def id(self) -> str:
        return self.task.id

    @property
    def task_type(self) -> str:
        return self.task.family

    @property
    def horizon(self) -> int:
        return len(self.task.gt_plan)

    def run(self, steps: Sequence[Step]) -> Run:
        goal = self.task.goal_spec()
        r = run_plan(self.domain, steps, self.task.init_graph(), goal)
        return Run(bool(steps), ExecutedIn.SIMULATOR, r.executable, r.success, r.success, _gc(goal, r.unmet),
                   r.message, r.error, r.unmet, r.script, r.additional_steps, r.class_success)

    def fidelity(self, steps: Sequence[Step], affords: Affords | None) -> None:
        return None


def run_program(task: VHTask) -> Judgement:
    """The task's GT program, line by line in the simulator, then its goal. As for plans, an additional step
    (its effect already holds) is reported but execution goes on; any other error stops it."""
    env = VirtualHomeEnv(task.init_graph())
    failure, additional = None, []
    for line in task.program:
        res = env.step(line)
        if res.ok:
            continue
        if res.category != "additional_step":
            failure = res
            break
        additional.append(res)
    goal = task.goal_spec()
    unmet = tuple(goal.unmet(env.graph(), env.executed()))
    shown = failure or (additional[0] if additional else None)
    by_class = failure is None and not goal.unmet(env.graph(), env.executed(), by_class=True)
    success = failure is None and not unmet
    run = Run(True, ExecutedIn.SIMULATOR, failure is None, success, success, _gc(goal, unmet),
              shown.message if shown else "", failure.category if failure else "", unmet, env.executed(),
              len(additional), by_class)
    return record(task.id, task.family, len(task.gt_plan), task.program, run, graph_ok=True)


def planner_view(domain: Domain, task: VHTask) -> tuple[dict[str, list[str]], tuple[tuple[str, ...], ...]]:
    """(env_objects, initial atoms) the planner gets for a task in `domain`'s names: what a user has before
    planning — the scene (`scene.scene_objects`) and the instruction; no goal, no GT program, no GT objects."""
    graph = task.init_graph()
    view = scene_view(domain, graph, scene_objects(graph, task.instruction))
    return view.env_objects, view.initial
