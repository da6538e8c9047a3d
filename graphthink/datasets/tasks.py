"""A task type bound to objects: its ground goal, instruction, GT plan (by search) and critical steps."""

from __future__ import annotations

import random
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

from graphthink.datasets.scene import Scene
from graphthink.datasets.text import render
from graphthink.plan import Step
from graphthink.search import astar_plan, make_problem
from graphthink.simulate import GoalAtom, ground_goal
from gtdomain.ir import TaskType


@dataclass(frozen=True)
class TaskInstance:
    task: TaskType
    args: dict[str, str]

    def goal(self) -> tuple[GoalAtom, ...]:
        return ground_goal(self.task.goal, self.args)

    def instruction(self, rng: random.Random) -> str:
        return render(rng.choice(self.task.templates), self.args)

    def critical(self, plan: Sequence[Step]) -> list[Step]:
        """The task's critical subtasks bound to its arguments; a `_` takes the value the GT plan uses."""
        out = []
        for c in self.task.critical:
            args = [None if t.kind == "any" else t.ground(self.args) for t in c.args]
            for s in plan:
                if s.action == c.subtask and len(s.args) >= len(args) and all(
                        a is None or a == b for a, b in zip(args, s.args, strict=False)):
                    args = [b if a is None else a for a, b in zip(args, s.args, strict=False)]
                    break
            out.append(Step(c.subtask, tuple(a if a is not None else "_" for a in args)))
        return out


def goal_objects(goal: Sequence[GoalAtom]) -> frozenset[str]:
    return frozenset(a for g in goal for a in g.atom[1:])


def tidy(goal: Sequence[GoalAtom]):
    """Objects the goal does not mention are only put down on surfaces the goal does not mention either."""
    named = goal_objects(goal)

    def allowed(step: Step) -> bool:
        if not step.args or step.args[0] in named:
            return True
        return step.action != "PutPickObject" and not any(a in named for a in step.args[1:])

    return allowed


def sample_args(task: TaskType, sc: Scene, counts: Mapping[str, int], rng: random.Random) -> dict[str, str] | None:
    """Objects for the task's parameters such that every goal literal is reachable in the scene and the
    scene has enough instances for counted goals (`in(o, r) * 2`); all parameters bind distinct objects."""
    values: dict[str, str] = {}
    for prm in task.params:
        pool = sorted({n for c in prm.classes for n in sc.env_objects.get(c, ())})
        if prm.default is not None and prm.default in pool:
            pool = [prm.default]
        rng.shuffle(pool)
        for name in pool:
            if _base(sc, name) in {_base(sc, v) for v in values.values()}:
                continue
            values[prm.name] = name
            if _consistent(task, values, sc, counts):
                break
            del values[prm.name]
        else:
            return None
    return values


def count_args(task: TaskType, sc: Scene, counts: Mapping[str, int], limit: int, budget: int = 20_000) -> int:
    """How many distinct bindings `sample_args` could return in this scene, counted up to `limit`. A search
    that needs more than `budget` partial bindings (many parameters, few of them constrained early) proves
    nothing, so it answers `limit`: the result stays an upper bound."""
    pools = []
    for prm in task.params:
        pool = sorted({n for c in prm.classes for n in sc.env_objects.get(c, ())})
        pools.append([prm.default] if prm.default is not None and prm.default in pool else pool)
    found = visited = 0

    def walk(i: int, values: dict[str, str]) -> None:
        nonlocal found, visited
        visited += 1
        if visited > budget:
            found = limit
        if found >= limit:
            return
        if i == len(pools):
            found += 1
            return
        name = task.params[i].name
        used = {_base(sc, v) for v in values.values()}
        for value in pools[i]:
            if _base(sc, value) in used:
                continue
            values[name] = value
            if _consistent(task, values, sc, counts):
                walk(i + 1, values)
            del values[name]
            if found >= limit:
                return

    if limit > 0:
        walk(0, {})
    return found


def _base(sc: Scene, name: str) -> str:
    """`TomatoSliced` -> `Tomato`: a task never uses an object and its own slices in two roles."""
    for suffix in sc.domain.derived_suffixes:
        if name.endswith(suffix) and len(name) > len(suffix):
            return name[: -len(suffix)]
    return name


def _consistent(task: TaskType, values: Mapping[str, str], sc: Scene, counts: Mapping[str, int]) -> bool:
    for lit in task.goal:
        if any(t.kind == "param" and t.value not in values for t in lit.args):
            continue
        atom = lit.ground(dict(values))
        if lit.positive and atom not in sc.reachable:
            return False
        if lit.count > 1 and counts.get(atom[1], 0) < lit.count:
            return False
    return True


def tool_classes(sc: Scene) -> tuple[str, ...]:
    """Meta-classes a subtask takes with a default, as a tool (`SliceObject(o: obj, k: knife = Knife)`); the
    `spec` targets (`HeatObject(o, s: spec = Microwave)`) are the task's to name, not tools."""
    return tuple(sorted({c for s in sc.domain.subtasks for p in s.params if p.default for c in p.classes} - {"spec"}))


def draw_tools(sc: Scene, rng: random.Random) -> Scene:
    """The scene with one tool per tool class drawn by `rng` among the scene's (a kitchen's Knife or its
    ButterKnife): GT plans leave the others alone. Without it the search's tie-break takes the first every time,
    and a planner trained on that data cannot use the other where it is the only one."""
    unused: set[str] = set()
    for cls in tool_classes(sc):
        names = sc.env_objects.get(cls, [])
        if len(names) > 1:
            unused |= set(names) - {rng.choice(names)}
    return replace(sc, unused_tools=frozenset(unused))


def _leaving(avoid: frozenset[str], allowed: Callable[[Step], bool] | None) -> Callable[[Step], bool]:
    """`allowed` (None: every step) without the steps that touch an object of `avoid`."""
    return lambda step: not avoid.intersection(step.args) and (allowed is None or allowed(step))


def gt_plan(inst: TaskInstance, sc: Scene, max_depth: int = 16) -> list[Step] | None:
    """The shortest graph-valid plan over the scene's afforded steps (tidy first, unrestricted as fallback)."""
    return plan_for_goal(inst.goal(), sc, max_depth)


def plan_for_goal(goal: Sequence[GoalAtom], sc: Scene, max_depth: int = 16) -> list[Step] | None:
    """The shortest graph-valid plan reaching `goal` (tidy first, unrestricted as fallback) that leaves the
    scene's unused tools alone unless the goal names them (and, failing that, one that uses them)."""
    avoid = sc.unused_tools - goal_objects(goal)
    filters = [tidy(goal), None]
    if avoid:
        filters = [_leaving(avoid, f) for f in filters] + filters
    for allowed in filters:
        problem = make_problem(sc.domain, sc.env_objects, goal, allowed=allowed, steps=sc.steps)
        res = astar_plan(problem, max_depth=max_depth)
        if res.plan is not None:
            return list(res.plan)
    return None
