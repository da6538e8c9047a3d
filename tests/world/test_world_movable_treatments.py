"""Movable receptacles are heated, cooled and cleaned as ALFRED allows (VAL_ACTION_OBJECTS): a Mug heated, a Pan
cooled, a Plate cleaned pass the compiled task graph, the domain's semantics and the world."""

from __future__ import annotations

import pytest

from compiler.taskgraph import explain
from graphthink.datasets.world_check import run_in_semantics, run_in_world
from graphthink.envs.alfred import AlfredWorld, classes
from graphthink.plan import Step
from graphthink.planner.verify import Level, verify_steps
from graphthink.search import graph_valid
from graphthink.simulate import ground_goal

FLOOR_PLAN, SEED = "FloorPlan1", 0
CASES = [  # (task type, treatment subtask, container, appliance, meta-class, ALFRED list)
    ("pick_heat_then_place_in_recep", "HeatObject", "Mug", "Microwave", "heatable", "heatable"),
    ("pick_cool_then_place_in_recep", "CoolObject", "Pan", "Fridge", "coolable", "coolable"),
    ("pick_clean_then_place_in_recep", "CleanObject", "Plate", "SinkBasin", "cleanable", "cleanable"),
]


def _plan(treat: str, o: str, s: str) -> list[Step]:
    return [Step("PickupObject", (o,)), Step("GotoLocation", (s,)), Step(treat, (o, s)),
            Step("GotoLocation", ("CounterTop",)), Step("PutObject", (o, "CounterTop"))]


@pytest.mark.parametrize(("task_type", "treat", "o", "s", "metaclass", "flag"), CASES)
def test_graph_admits_container_treatment(alfred_domain, task_type, treat, o, s, metaclass, flag):
    d = alfred_domain
    members = set(d.metaclass_by_name[metaclass].members)
    assert members == getattr(classes(), flag)  # ALFRED's list, read as data
    assert o in members and o in d.metaclass_by_name["mov"].members
    assert d.subtask_by_name[treat].params[0].classes == (metaclass,)
    assert d.task_by_name[task_type].params[0].classes == (metaclass,)
    into, out = explain(d, "PickupObject", treat), explain(d, treat, "PutObject")
    assert into.edge and into.binding == {"target.o": "source.o"}
    assert out.edge and out.binding.get("target.o") == "source.o"
    assert graph_valid(d, _plan(treat, o, s))


@pytest.mark.parametrize(("task_type", "treat", "o", "s", "metaclass", "flag"), CASES)
def test_semantics_and_world_execute_container_treatment(alfred_domain, task_type, treat, o, s, metaclass, flag):
    d = alfred_domain
    world = AlfredWorld.from_floor_plan(FLOOR_PLAN, SEED)
    env = world.env_objects(d)
    plan = _plan(treat, o, s)
    args = {"o": o, "r": "CounterTop"}
    task = d.task_by_name[task_type]
    v = verify_steps(d, plan, env)
    assert v.valid, [e.message for e in v.errors]
    assert run_in_semantics(d, env, plan, ground_goal(task.goal, args)).success
    check = run_in_world(d, FLOOR_PLAN, SEED, plan, task, args)
    assert check.supported and check.success, check.message


def test_items_not_in_alfreds_list_are_rejected(alfred_domain):
    """A Knife is cleanable but not heatable in ALFRED: HeatObject(Knife) fails node-level verification."""
    d = alfred_domain
    env = AlfredWorld.from_floor_plan(FLOOR_PLAN, SEED).env_objects(d)
    plan = [Step("PickupObject", ("Knife",)), Step("HeatObject", ("Knife", "Microwave"))]
    assert not verify_steps(d, plan, env).ok(Level.NODE)
    assert verify_steps(d, [plan[0], Step("CleanObject", ("Knife", "SinkBasin"))], env).valid
