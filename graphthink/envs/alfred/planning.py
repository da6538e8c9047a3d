"""ALFRED's planner in the other direction: solve a task with a classical planner (Fast Downward through
unified-planning) on the corrected alfred.pddl, and abstract its low-level plan into alfred.gt subtasks.

    task = problem(world, goal_literals, values)      # PddlTask, no plan: the scene and the goal
    plan = Solver().solve(task)                       # (action, args...) atoms, or None
    steps = abstract(plan)                            # [Step("PickupObject", ("Mug",)), ...]

The abstraction drops navigation (every subtask's translation navigates itself), names instances by their
type ("Mug_2" -> "Mug"), and merges "put o into container m, pick m up" into PutPickObject(o, m).
"""

from __future__ import annotations

import re
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path

from graphthink.envs.alfred.data import SLICES_PER_OBJECT
from graphthink.envs.alfred.pddl import FIXED_DOMAIN, Atom, PddlTask, Validator, _goal, _scene, pname
from graphthink.envs.alfred.world import AlfredWorld
from graphthink.plan import Step
from gtdomain.ir import Literal

_ACTIONS = {n.lower(): n for n in re.findall(r"\(:action (\w+)", FIXED_DOMAIN.read_text(encoding="utf-8"))}
_PICKS = ("PickupObject", "PickupReceptacleObject", "PickupObjectFromReceptacleObject")
_PUTS = ("PutObject", "PutReceptacleObject")
_TREAT = ("HeatObject", "CoolObject", "CleanObject")
_SLICES = ("SliceObject", "SliceObjectInReceptacleObject")


def slice_ids(world: AlfredWorld) -> list[tuple[str, str, str]]:
    """(slice id, slice type, parent) for every sliceable object: the slices a plan may create."""
    out, made = [], {}
    for o in world.objects.values():
        if o.type in world.cls.sliceable and not o.gone:
            stype = o.type + "Sliced"
            for _ in range(SLICES_PER_OBJECT):
                made[stype] = made.get(stype, 0) + 1
                out.append((f"{stype}|{made[stype]}", stype, o.id))
    return out


def relevant(world: AlfredWorld, goal: Sequence[Literal], values: Mapping[str, str]) -> set[str]:
    """Instances a plan for the goal can involve: those of the goal's types (a slice's whole object, and the
    knives that cut it), portable containers when the goal names one, and the containers they stand in.
    Nothing else changes what the goal's objects can do in alfred.pddl, so the rest is left out."""
    types = {t.ground(dict(values)) for lit in goal for t in lit.args}
    types |= {t[: -len("Sliced")] for t in types if t.endswith("Sliced")}
    if any(t.endswith("Sliced") for t in types):
        types |= {"Knife", "ButterKnife"}
    keep = {o.id for o in world.objects.values() if o.type in types}
    keep |= {d.id for d in world.plan.devices if d.type in types}
    changed = True
    while changed:  # an object inside a container is taken out of it: keep the container too
        more = {world.objects[i].parent for i in keep if i in world.objects} & set(world.objects)
        changed = not more <= keep
        keep |= more
    return keep


def problem(world: AlfredWorld, goal: Sequence[Literal], values: Mapping[str, str], name: str = "task") -> PddlTask:
    """The PDDL problem of reaching `goal` (bound by `values`) from `world`'s scene, over the relevant objects."""
    keep = relevant(world, goal, values)
    slices = [s for s in slice_ids(world) if s[2] in keep]
    objects, init = _scene(world, slices)
    dropped = {pname(o.id) for o in world.objects.values() if o.id not in keep}
    dropped |= {pname(d.id) for d in world.plan.devices if d.id not in keep}
    objects = tuple(o for o in objects if o[0] not in dropped)
    init = tuple(a for a in init if not dropped.intersection(a[1:]))
    return PddlTask(name, objects, init, _goal(world, goal, values, slices), ())


def without_costs(domain_text: str) -> str:
    """alfred.pddl without its `total-cost` fluent: unified-planning hands a numeric fluent to Fast Downward as
    `:numeric-fluents`, which its translator refuses; any plan will do for the cross-check."""
    text = re.sub(r"\(increase \(total-cost\) \d+\)", "", domain_text)
    return re.sub(r"\(:functions\s*\(total-cost\) - number\s*\)", "", text)


class Solver:
    """Fast Downward (unified-planning's `fast-downward` engine) on alfred_fixed.pddl; the domain is parsed once."""

    def __init__(self, engine: str = "fast-downward") -> None:
        from unified_planning.shortcuts import OneshotPlanner

        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "alfred_plan.pddl"
            path.write_text(without_costs(FIXED_DOMAIN.read_text(encoding="utf-8")), encoding="utf-8")
            self.builder = Validator(path)
        self.planner = OneshotPlanner(name=engine)

    def solve(self, task: PddlTask, timeout: float = 60.0) -> tuple[Atom, ...] | None:
        """The planner's plan as (action, args...) atoms in the problem's own names, or None when it finds none."""
        p, _ = self.builder.build(replace(task, plan=()))
        res = self.planner.solve(p, timeout=timeout)
        if res.plan is None:
            return None
        names = {n.lower(): n for n, _ in task.objects}
        return tuple((_ACTIONS[a.action.name], *(names.get(str(x), str(x)) for x in a.actual_parameters))
                     for a in res.plan.actions)


def type_of(name: str) -> str:
    """ "Mug_2" -> "Mug" (pddl.pname of "Mug|2")."""
    return name.rsplit("_", 1)[0]


def abstract(plan: Sequence[Atom]) -> list[Step]:
    """alfred.pddl actions -> alfred.gt subtasks (see the module docstring)."""
    acts = [a for a in plan if a[0] != "GotoLocation"]
    out: list[Step] = []
    i = 0
    while i < len(acts):
        a, args = acts[i][0], acts[i][1:]
        if a in ("OpenObject", "CloseObject"):
            out.append(Step(a, (type_of(args[2]),)))
        elif a in _PICKS:
            out.append(Step("PickupObject", (type_of(args[2]),)))
        elif a in _PUTS:
            out.append(Step("PutObject", (type_of(args[2]), type_of(args[3]))))
        elif a == "PutObjectInReceptacleObject":
            o, m = type_of(args[3]), type_of(args[4])
            nxt = acts[i + 1] if i + 1 < len(acts) else None
            if nxt is not None and nxt[0] == "PickupReceptacleObject" and nxt[3] == args[4]:
                out.append(Step("PutPickObject", (o, m)))
                i += 1
            else:
                out.append(Step("PutObject", (o, m)))
        elif a in _TREAT:
            out.append(Step(a, (type_of(args[3]), type_of(args[2]))))
        elif a == "ToggleObject":
            out.append(Step("ToggleObject", (type_of(args[2]),)))
        elif a in _SLICES:
            out.append(Step("SliceObject", (type_of(args[2]), type_of(args[3]))))
        else:
            raise ValueError(f"no alfred.gt subtask for the PDDL action {a}")
        i += 1
    return out
