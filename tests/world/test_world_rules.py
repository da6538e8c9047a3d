"""ALFRED world rules: placement from real layouts, physical rules, state inference, observability, noise, goals."""

from __future__ import annotations

import pytest

from graphthink.domain import load_domain
from graphthink.envs.alfred import (
    AFFORDANCE,
    HALLUCINATION,
    NOT_VISIBLE,
    PRECONDITION,
    Action,
    AlfredWorld,
    PerceptionNoise,
    classes,
    floor_plans,
)


@pytest.fixture(scope="module")
def domain():
    return load_domain()


def kitchen(seed: int = 0) -> AlfredWorld:
    return AlfredWorld.from_floor_plan("FloorPlan1", seed)


def fetch(w: AlfredWorld, type_name: str) -> str:
    """Walk to an instance (the test knows where it is), open its container if closed, pick it up."""
    iid = w.instances(type_name)[0]
    assert w.step(Action("GotoLocation", iid)).ok
    for anc in w.ancestors(iid):
        if anc in w.receptacles and w.receptacles[anc].openable and anc not in w.opened:
            assert w.step(Action("OpenObject", anc)).ok
    fb = w.step(Action("PickupObject", iid))
    assert fb.ok, fb.message
    return iid


def put_down(w: AlfredWorld, receptacle_type: str) -> str:
    rid = w.instances(receptacle_type)[0]
    assert w.step(Action("GotoLocation", rid)).ok
    if w.receptacles[rid].openable and rid not in w.opened:
        assert w.step(Action("OpenObject", rid)).ok
    fb = w.step(Action("PutObject", w.held or "", rid))
    assert fb.ok, fb.message
    return rid


def test_all_120_floor_plans_load_with_valid_placement():
    cls = classes()
    assert len(floor_plans()) == 120
    for name in floor_plans():
        w = AlfredWorld.from_floor_plan(name, 3)
        assert w.receptacles and w.objects
        for o in w.objects.values():
            parent = w.receptacles[o.parent]  # nothing starts held or stacked
            assert cls.can_contain(parent.type, o.type), (name, o.id, parent.id)
        assert all(1 <= n <= 3 for n in w.counts().values())
        assert w.location in w.locations()


def test_placement_is_seeded_and_varies():
    a, b, c = kitchen(1), kitchen(1), kitchen(2)
    where = lambda w: {o.id: o.parent for o in w.objects.values()}  # noqa: E731
    assert where(a) == where(b) and a.location == b.location
    assert where(a) != where(c)
    many = [AlfredWorld.from_floor_plan(n, 0) for n in floor_plans()[:30]]
    closed = sum(1 for w in many for o in w.objects.values() if w.receptacles[o.parent].openable)
    assert closed > 0  # some objects start inside closed containers


def test_unknown_floor_plan_is_a_clear_error():
    with pytest.raises(KeyError, match="unknown floor plan 'FloorPlan999'"):
        AlfredWorld.from_floor_plan("FloorPlan999", 0)


def test_env_objects_lists_metaclasses_and_slices(domain):
    env = kitchen().env_objects(domain)
    assert {"obj", "rec", "mov", "spec"} <= set(env)
    assert "Microwave" in env["spec"] and "Microwave" in env["rec"]
    assert "Mug" in env["mov"] and "Mug" not in env["obj"]
    for t in env["obj"]:
        if t in classes().sliceable:
            assert t + "Sliced" in env["obj"]
    assert "DiningTable" in domain.metaclass_by_name["rec"].members  # extraction keeps ALFRED's table aliases


def test_closed_container_hides_and_blocks():
    w = kitchen()
    fridge = w.instances("Fridge")[0]
    fetch(w, "Apple")
    w.step(Action("GotoLocation", fridge))
    fb = w.step(Action("PutObject", "Apple", fridge))
    assert not fb.ok and fb.error == PRECONDITION and fb.message == f"{fridge} is closed"
    assert w.step(Action("OpenObject", fridge)).ok
    assert w.step(Action("PutObject", "Apple", fridge)).ok
    apple = next(s.id for s in w.observe().objects if s.type == "Apple")
    assert w.step(Action("CloseObject", fridge)).ok
    assert apple not in {s.id for s in w.observe().objects}  # inside a closed fridge: not visible
    fb = w.step(Action("PickupObject", apple))
    assert not fb.ok and fb.error == NOT_VISIBLE
    again = w.step(Action("CloseObject", fridge))
    assert not again.ok and again.error == PRECONDITION and "already closed" in again.message


def test_partial_observability_only_this_location():
    w = kitchen()
    obs = w.observe()
    here = set(obs.receptacles)
    for s in obs.objects:
        assert set(w.ancestors(s.id)) & here
    far = next(o for o in w.objects.values() if w.location_of(o.id) != w.location)
    assert far.id not in {s.id for s in obs.objects}
    fb = w.step(Action("PickupObject", far.id))
    assert not fb.ok and fb.error == NOT_VISIBLE and fb.message == f"no {far.id} visible here"


def test_slicing_needs_a_knife_and_makes_slices():
    w = kitchen()
    tomato = w.instances("Tomato")[0]
    w.step(Action("GotoLocation", tomato))
    for anc in w.ancestors(tomato):
        if w.receptacles[anc].openable:
            w.step(Action("OpenObject", anc))
    fb = w.step(Action("SliceObject", tomato))
    assert not fb.ok and fb.error == PRECONDITION and fb.message == "not holding a knife"
    fetch(w, "Knife")
    w.step(Action("GotoLocation", tomato))
    fb = w.step(Action("SliceObject", tomato))
    assert fb.ok and ("sliced", tomato) in fb.changes
    slices = [iid for kind, iid in fb.changes if kind == "created"]
    assert len(slices) == 3 and all(s.startswith("TomatoSliced|") for s in slices)
    assert w.objects[tomato].gone and w.state(tomato)["sliced"]
    mug = w.instances("Mug")[0]
    w.step(Action("GotoLocation", mug))
    for anc in w.ancestors(mug):
        if w.receptacles[anc].openable:
            w.step(Action("OpenObject", anc))
    fb = w.step(Action("SliceObject", mug))
    assert not fb.ok and fb.error == AFFORDANCE and fb.message == "a Mug cannot be sliced"


def test_heat_is_inferred_from_microwave_on_with_object_inside():
    w = kitchen()
    apple = fetch(w, "Apple")
    mw = w.instances("Microwave")[0]
    w.step(Action("GotoLocation", mw))
    w.step(Action("OpenObject", mw))
    w.step(Action("PutObject", apple, mw))
    fb = w.step(Action("ToggleObjectOn", mw))
    assert not fb.ok and fb.error == PRECONDITION and "is open" in fb.message
    w.step(Action("CloseObject", mw))
    assert not w.state(apple)["hot"]
    fb = w.step(Action("ToggleObjectOn", mw))
    assert fb.ok and ("hot", apple) in fb.changes and w.state(apple)["hot"]
    w.step(Action("ToggleObjectOff", mw))
    w.step(Action("OpenObject", mw))
    w.step(Action("PickupObject", apple))
    fridge = put_down(w, "Fridge")
    w.step(Action("CloseObject", fridge))
    assert w.state(apple)["cold"] and w.state(apple)["hot"]  # ALFRED's heated/cooled sets are independent


def test_cool_on_closing_fridge_and_clean_under_running_faucet():
    w = kitchen()
    apple = fetch(w, "Apple")
    fridge = put_down(w, "Fridge")
    assert not w.state(apple)["cold"]
    fb = w.step(Action("CloseObject", fridge))
    assert ("cold", apple) in fb.changes and w.state(apple)["cold"]
    w.step(Action("OpenObject", fridge))
    w.step(Action("PickupObject", apple))
    put_down(w, "SinkBasin")
    assert not w.state(apple)["clean"]
    fb = w.step(Action("ToggleObjectOn", "Faucet"))
    assert fb.ok and w.state(apple)["clean"]
    fork = fetch(w, "Fork")
    put_down(w, "SinkBasin")  # put in while the water runs: ALFRED cleans on switching the faucet on
    assert not w.state(fork)["clean"]
    w.step(Action("ToggleObjectOff", "Faucet"))
    fb = w.step(Action("ToggleObjectOn", "Faucet"))
    assert ("clean", fork) in fb.changes and w.state(fork)["clean"]
    bowl = fetch(w, "Bowl")
    put_down(w, "Microwave")
    w.step(Action("CloseObject", "Microwave"))
    assert w.step(Action("ToggleObjectOn", "Microwave")).ok
    assert not w.state(bowl)["hot"]  # a Bowl may go in a microwave but is not Heatable in ALFRED


def test_feedback_for_hand_and_affordance_errors():
    w = kitchen()
    fetch(w, "Apple")
    fb = w.step(Action("PickupObject", "Apple"))
    assert not fb.ok and fb.error == PRECONDITION and fb.message.startswith("hand is full")
    fb = w.step(Action("PutObject", "Knife", "CounterTop"))
    assert not fb.ok and fb.error == PRECONDITION and fb.message.startswith("not holding Knife")
    toaster = w.instances("Toaster")[0]
    w.step(Action("GotoLocation", toaster))
    fb = w.step(Action("PutObject", "Apple", toaster))
    assert not fb.ok and fb.error == AFFORDANCE and fb.message == "Apple cannot be put in/on a Toaster"
    fb = w.step(Action("GotoLocation", "Bathtub"))
    assert not fb.ok and fb.error == HALLUCINATION and fb.message == "there is no Bathtub in this scene"
    fb = w.step(Action("OpenObject", toaster))
    assert not fb.ok and fb.error == AFFORDANCE


def test_navigation_costs_grid_steps():
    w = kitchen()
    target = max(w.locations(), key=lambda lc: w.distance(w.location, lc))
    start = w.location
    fb = w.step(Action("GotoLocation", w.receptacles_at(target)[0]))
    assert fb.ok and fb.cost == w.distance(start, target) > 0 and w.nav_cost == fb.cost


def test_noise_is_seeded_and_deterministic():
    def seen(noise: PerceptionNoise) -> list[tuple[str, str | None]]:
        w = AlfredWorld.from_floor_plan("FloorPlan1", 0, noise)
        out = []
        for loc in w.locations():
            w.step(Action("GotoLocation", w.receptacles_at(loc)[0]))
            out += [(s.id, s.parent) for s in w.observe().objects]
        return out

    clean = seen(PerceptionNoise())
    a = seen(PerceptionNoise(miss=0.3, wrong_relation=0.3, seed=7))
    assert a == seen(PerceptionNoise(miss=0.3, wrong_relation=0.3, seed=7))
    assert a != seen(PerceptionNoise(miss=0.3, wrong_relation=0.3, seed=8))
    assert len(a) < len(clean)
    truth = dict(clean)
    assert any(truth[i] != p for i, p in a)  # some wrong relations


def test_goal_is_checked_at_instance_level(domain):
    heat = domain.task_by_name["pick_heat_then_place_in_recep"]
    w = kitchen()
    apples = w.instances("Apple")
    assert len(apples) >= 2
    fetch(w, "Apple")  # apples[0]
    put_down(w, "Microwave")
    w.step(Action("CloseObject", "Microwave"))
    w.step(Action("ToggleObjectOn", "Microwave"))
    w.step(Action("ToggleObjectOff", "Microwave"))
    # a different (cold) apple on the counter must not satisfy hot(o), in(o, CounterTop)
    other = apples[1]
    w.step(Action("GotoLocation", other))
    for anc in w.ancestors(other):
        if w.receptacles[anc].openable and anc not in w.opened:
            w.step(Action("OpenObject", anc))
    w.step(Action("PickupObject", other))
    put_down(w, "CounterTop")
    rep = w.check_goal(heat, {"o": "Apple", "r": "CounterTop"})
    assert not rep.success and rep.satisfied == 1 and rep.gc == 0.5
    two = domain.task_by_name["pick_two_obj_and_place"]
    rep2 = w.check_goal(two, {"o": "Apple", "r": "CounterTop"})
    assert len(rep2.conditions) == 2 and rep2.satisfied == 1
    w.step(Action("GotoLocation", "Microwave"))
    w.step(Action("OpenObject", "Microwave"))
    w.step(Action("PickupObject", apples[0]))
    w.step(Action("GotoLocation", other))
    assert w.step(Action("PutObject", apples[0], w.parent_of(other) or "")).ok
    rep = w.check_goal(heat, {"o": "Apple", "r": "CounterTop"})
    assert rep.success and rep.assignment["Apple"] == apples[0]
    assert w.check_goal(two, {"o": "Apple", "r": "CounterTop"}).success


def test_copy_is_independent():
    w = kitchen()
    c = w.copy()
    fetch(c, "Apple")
    assert w.held is None and c.held is not None
    assert w.parent_of(c.held) is not None


def test_malformed_actions_and_types_in_view():
    w = kitchen()
    assert w.step(Action("Fly", "Apple|1")).error == "invalid"
    assert w.step(Action("PutObject", "Apple|1")).error == "invalid"
    assert w.step(Action("PickupObject", "Apple|1", "CounterTop|1")).error == "invalid"
    fb = w.step(Action("GotoLocation", "Apple"))
    assert fb.error == "invalid" and "instance id" in fb.message
    apple = w.instances("Apple")[0]
    w.step(Action("GotoLocation", apple))
    for anc in w.ancestors(apple):
        if w.receptacles[anc].openable:
            w.step(Action("OpenObject", anc))
    fb = w.step(Action("PickupObject", "Apple"))  # a type: the one in view
    assert fb.ok and fb.subject == apple and w.held == apple
    assert w.history[-1] is fb and w.steps == len(w.history)
