"""ALFRED's planner in the other direction: a Fast Downward plan on alfred_fixed.pddl, abstracted into alfred.gt
subtasks, is accepted by the task graph and the semantics and executes in the world."""

from __future__ import annotations

import pytest

from graphthink.datasets.world_check import run_in_semantics, run_in_world
from graphthink.envs.alfred import AlfredWorld
from graphthink.envs.alfred.pddl import FIXED_DOMAIN
from graphthink.envs.alfred.planning import abstract, problem, relevant, without_costs
from graphthink.plan import Step
from graphthink.search import graph_valid
from graphthink.simulate import ground_goal


def test_abstraction_of_low_level_plan():
    plan = [("GotoLocation", "agent0", "loc_0", "loc_3", "CounterTop_1"),
            ("PickupObject", "agent0", "loc_3", "Tomato_1", "CounterTop_1"),
            ("PutObjectInReceptacleObject", "agent0", "loc_3", "TomatoType", "Tomato_1", "Pan_2", "CounterTop_1",
             "PanType"),
            ("PickupReceptacleObject", "agent0", "loc_3", "Pan_2", "CounterTop_1"),
            ("OpenObject", "agent0", "loc_5", "Fridge_1"),
            ("CoolObject", "agent0", "loc_5", "Fridge_1", "Pan_2"),
            ("PutReceptacleObject", "agent0", "loc_5", "Pan_2", "Fridge_1", "PanType", "FridgeType"),
            ("SliceObject", "agent0", "loc_3", "Apple_1", "ButterKnife_1", "CounterTop_1")]
    assert abstract(plan) == [Step("PickupObject", ("Tomato",)), Step("PutPickObject", ("Tomato", "Pan")),
                              Step("OpenObject", ("Fridge",)), Step("CoolObject", ("Pan", "Fridge")),
                              Step("PutObject", ("Pan", "Fridge")), Step("SliceObject", ("Apple", "ButterKnife"))]
    with pytest.raises(ValueError, match=r"no alfred\.gt subtask"):
        abstract([("look", "agent0", "loc_0")])


def test_problem_keeps_the_goal_objects_only(alfred_domain):
    world = AlfredWorld.from_floor_plan("FloorPlan1", 0)
    task = alfred_domain.task_by_name["pick_heat_then_place_in_recep"]
    keep = relevant(world, task.goal, {"o": "Mug", "r": "CounterTop"})
    assert keep and {world.type_of(i) for i in keep} <= {"Mug"} | set(world.cls.movable)
    assert "total-cost" not in without_costs(FIXED_DOMAIN.read_text(encoding="utf-8"))


def test_fast_downward_plan_is_accepted(alfred_domain):
    pytest.importorskip("up_fast_downward")
    from graphthink.envs.alfred.planning import Solver

    d, fp, seed = alfred_domain, "FloorPlan1", 0
    task, values = d.task_by_name["pick_heat_then_place_in_recep"], {"o": "Mug", "r": "CounterTop"}
    world = AlfredWorld.from_floor_plan(fp, seed)
    plan = Solver().solve(problem(world, task.goal, values))
    assert plan is not None
    steps = abstract(plan)
    assert Step("HeatObject", ("Mug", "Microwave")) in steps
    assert steps[0].action in d.start_subtasks and graph_valid(d, steps)
    assert run_in_semantics(d, world.env_objects(d), steps, ground_goal(task.goal, values)).success
    assert run_in_world(d, fp, seed, steps, task, values).success
