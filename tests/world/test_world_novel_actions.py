"""The nine AI2-THOR interactions of domains/alfred_novel.gt in the ALFRED world: each rule (success and a clear
failure), instance-level goal checks of the novel predicates, and generated novel tasks executed in the world."""

from __future__ import annotations

import pytest

from graphthink.datasets import generate, spec_for
from graphthink.datasets.world_check import run_in_world, world_supports
from graphthink.domain import load_domain
from graphthink.envs.alfred import AFFORDANCE, HALLUCINATION, PRECONDITION, Action, AlfredWorld
from graphthink.envs.alfred.types import NOVEL_ACTIONS
from graphthink.executor import Executor
from graphthink.plan import Step

NOVEL = "domains/alfred_novel.gt"


@pytest.fixture(scope="module")
def novel_domain():
    return load_domain(NOVEL)


@pytest.fixture
def world() -> AlfredWorld:
    return AlfredWorld.from_floor_plan("FloorPlan1", seed=0)  # a kitchen: mugs, eggs, potatoes, sink, stove


def ok(w: AlfredWorld, name: str, target: str) -> str:
    fb = w.step(Action(name, target))
    assert fb.ok, fb.message
    return fb.subject or target


def fail(w: AlfredWorld, name: str, target: str, kind: str, words: str) -> None:
    fb = w.step(Action(name, target))
    assert not fb.ok and fb.error == kind and words in fb.message, fb.message


def take(w: AlfredWorld, otype: str) -> str:
    """Go to the first instance of a type, open its container if closed, pick it up."""
    oid = w.instances(otype)[0]
    ok(w, "GotoLocation", oid)
    for anc in w.ancestors(oid):
        if anc in w.receptacles and w.receptacles[anc].openable and anc not in w.opened:
            ok(w, "OpenObject", anc)
    ok(w, "PickupObject", oid)
    return oid


def goto(w: AlfredWorld, rtype: str) -> str:
    return ok(w, "GotoLocation", rtype)


def test_break_object(world: AlfredWorld) -> None:
    egg = world.instances("Egg")[0]
    fail(world, "BreakObject", egg, "not_visible", "no Egg|1")
    ok(world, "GotoLocation", egg)
    assert ok(world, "BreakObject", "Egg") == egg and world.state(egg)["broken"]
    fail(world, "BreakObject", egg, PRECONDITION, "already broken")
    take(world, "Apple")
    fail(world, "BreakObject", "Apple", AFFORDANCE, "a Apple cannot be broken")
    fail(world, "BreakObject", "Sofa", HALLUCINATION, "no Sofa in this scene")


def test_fill_and_empty(world: AlfredWorld) -> None:
    fail(world, "FillObjectWithLiquid", "Mug", PRECONDITION, "not holding Mug")
    mug = take(world, "Mug")
    if {world.receptacles[r].type for r in world.receptacles_at(world.location)} & {"SinkBasin", "CoffeeMachine"}:
        goto(world, "Fridge")
    fail(world, "FillObjectWithLiquid", mug, PRECONDITION, "no water here")
    fail(world, "EmptyLiquidFromObject", mug, PRECONDITION, "is not filled")
    goto(world, "SinkBasin")
    ok(world, "FillObjectWithLiquid", "Mug")
    assert world.state(mug)["filled"]
    ok(world, "EmptyLiquidFromObject", mug)
    st = world.state(mug)
    assert st["emptied"] and not st["filled"]
    assert world.step(Action("PutObject", mug, world.instances("SinkBasin")[0])).ok
    take(world, "Apple")
    goto(world, "SinkBasin")
    fail(world, "FillObjectWithLiquid", "Apple", AFFORDANCE, "cannot be filled")


def test_throw_lands_in_the_faced_receptacle_or_on_the_floor(world: AlfredWorld) -> None:
    fail(world, "ThrowObject", "Egg", PRECONDITION, "hand is empty")
    egg = take(world, "Egg")
    can = goto(world, "GarbageCan")
    ok(world, "ThrowObject", egg)
    assert world.held is None and world.state(egg)["thrown"] and can in world.ancestors(egg)
    pot = take(world, "Pot")  # a pot does not fit ALFRED's garbage can: it falls on the floor in front of it
    goto(world, "GarbageCan")
    fb = world.step(Action("ThrowObject", pot))
    assert fb.ok and "the floor" in fb.message and world.ancestors(pot) == []
    assert world.location_of(pot) == world.location and world.is_visible(pot)
    assert any(s.id == pot for s in world.observe().objects)
    ok(world, "PickupObject", pot)  # picked up from the floor again
    assert world.held == pot


def test_dirty_then_clean(world: AlfredWorld) -> None:
    mug = take(world, "Mug")
    goto(world, "SinkBasin")
    sink = world.instances("SinkBasin")[0]
    world.step(Action("PutObject", mug, sink))
    ok(world, "ToggleObjectOn", "Faucet")
    ok(world, "ToggleObjectOff", "Faucet")
    assert world.state(mug)["clean"]
    ok(world, "DirtyObject", mug)
    st = world.state(mug)
    assert st["dirty"] and not st["clean"]
    ok(world, "ToggleObjectOn", "Faucet")  # washing cleans it again; it stays "was made dirty"
    st = world.state(mug)
    assert st["dirty"] and st["clean"]
    take(world, "Apple")
    fail(world, "DirtyObject", "Apple", AFFORDANCE, "cannot be made dirty")


def test_cook_needs_a_heat_source(world: AlfredWorld) -> None:
    potato = take(world, "Potato")
    goto(world, "SinkBasin")
    fail(world, "CookObject", potato, PRECONDITION, "nothing here to cook")
    goto(world, "StoveBurner")
    ok(world, "CookObject", "Potato")
    assert world.state(potato)["cooked"]
    w2 = AlfredWorld.from_floor_plan("FloorPlan1", seed=0)
    take(w2, "Egg")
    goto(w2, "StoveBurner")
    fail(w2, "CookObject", "Egg", AFFORDANCE, "cannot be cooked")


def test_use_up(world: AlfredWorld) -> None:
    fail(world, "UseUpObject", "DishSponge", PRECONDITION, "not holding DishSponge")
    sponge = take(world, "DishSponge")
    ok(world, "UseUpObject", sponge)
    assert world.state(sponge)["used_up"]
    fail(world, "UseUpObject", sponge, PRECONDITION, "already used up")


def test_drop_and_push(world: AlfredWorld) -> None:
    fail(world, "DropHandObject", "Apple", PRECONDITION, "hand is empty")
    apple = take(world, "Apple")
    fail(world, "PushObject", apple, PRECONDITION, "while holding it")
    here = world.location
    ok(world, "DropHandObject", apple)
    assert world.held is None and world.state(apple)["dropped"] and world.location_of(apple) == here
    ok(world, "PushObject", "Apple")
    assert world.state(apple)["pushed"]
    goto(world, "SinkBasin")
    fail(world, "PushObject", apple, "not_visible", "no Apple|")
    fail(world, "PushObject", "SinkBasin", AFFORDANCE, "cannot be pushed")


def test_copy_keeps_novel_state(world: AlfredWorld) -> None:
    apple = take(world, "Apple")
    ok(world, "DropHandObject", apple)
    c = world.copy()
    ok(c, "PickupObject", apple)
    assert world.held is None and apple in world.floor and c.held == apple and apple not in c.floor
    assert c.state(apple)["dropped"]


def test_goal_check_of_novel_predicates(world: AlfredWorld, novel_domain) -> None:
    task = novel_domain.task_by_name["break_and_throw"]
    egg = take(world, "Egg")
    assert not world.check_goal(task, {"o": "Egg"}).success
    goto(world, "GarbageCan")
    ok(world, "ThrowObject", egg)
    rep = world.check_goal(task, {"o": "Egg"})
    assert not rep.success and rep.satisfied == 2  # thrown and in the can, not broken
    ok(world, "BreakObject", egg)
    rep = world.check_goal(task, {"o": "Egg", "r": "GarbageCan"})
    assert rep.success and rep.assignment["Egg"] == egg


def test_world_supports_every_novel_subtask(novel_domain) -> None:
    table = novel_domain.translations["alfred"]
    names = {a.action for tr in table.values() for a in tr.steps}
    assert set(NOVEL_ACTIONS) <= names
    assert world_supports(novel_domain, [Step(n, ()) for n in table])


def test_executor_grounds_novel_subtasks(novel_domain) -> None:
    w = AlfredWorld.from_floor_plan("FloorPlan1", seed=0)
    ex = Executor(w, novel_domain)
    plan = [Step("PickupObject", ("Mug",)), Step("FillObjectWithLiquid", ("Mug", "SinkBasin")),
            Step("PutObject", ("Mug", "CounterTop")), Step("PickupObject", ("Egg",)),
            Step("ThrowObject", ("Egg", "GarbageCan"))]
    task = novel_domain.task_by_name["break_and_throw"]
    res = ex.run_plan(plan, task=task, args={"o": "Egg"})
    assert res.steps_done == len(plan) and not res.success  # not broken: goal unmet
    names = [t.action.name for t in res.low_level_trace]
    assert names[-2:] == ["GotoLocation", "ThrowObject"] and "FillObjectWithLiquid" in names
    mug, egg = res.subtasks[0].bound["Mug"], res.subtasks[3].bound["Egg"]
    assert w.state(mug)["filled"] and w.state(egg)["thrown"] and w.instances("GarbageCan")[0] in w.ancestors(egg)
    r = ex.run_subtask(Step("BreakObject", ("Egg",)))
    assert r.ok and w.state(egg)["broken"] and w.check_goal(task, {"o": "Egg"}).success


@pytest.fixture(scope="module")
def novel_rows():
    return list(generate(spec_for("novel"), n=20, seed=7, progress=False))


def test_generated_novel_tasks_run_in_the_world(novel_domain, novel_rows) -> None:
    assert {r.task_type for r in novel_rows} == set(spec_for("novel").task_types)
    for row in novel_rows:
        task = novel_domain.task_by_name[row.task_type]
        steps = [Step.parse(t) for t in row.gt_plan]
        check = run_in_world(novel_domain, row.floor_plan, row.seed, steps, task, row.task_args)
        assert check.supported and check.success and check.gc == 1.0, (row.id, check.message)
        used = {t.action.name for t in check.result.low_level_trace} & set(NOVEL_ACTIONS)
        assert used, row.id
        for k in range(len(steps)):  # drop any one step: the plan fails in the world
            broken = steps[:k] + steps[k + 1:]
            bad = run_in_world(novel_domain, row.floor_plan, row.seed, broken, task, row.task_args)
            assert bad.supported and not bad.success, (row.id, steps[k].text())
