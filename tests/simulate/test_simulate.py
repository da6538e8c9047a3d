"""The one plan simulator: per-step state, statuses, first failure, goal check, and the next-step set."""

from __future__ import annotations

import random

from graphthink.plan import Step
from graphthink.planner.verify import verify_steps
from graphthink.simulate import GoalAtom, Simulator, StepStatus, TraceStatus, next_steps, simulate

ENV = {"obj": ["Apple", "Knife", "Tomato"], "rec": ["CounterTop", "Fridge", "Microwave", "SinkBasin"],
       "mov": ["Bowl"], "spec": ["Fridge", "Microwave", "SinkBasin"]}
GOAL = (GoalAtom(("in", "Apple", "CounterTop")), GoalAtom(("hot", "Apple")))


def S(text: str) -> Step:
    return Step.parse(text)


def test_valid_plan_states_and_goal(alfred_domain):
    plan = [S("PickupObject(Apple)"), S("HeatObject(Apple)"), S("PutObject(Apple, CounterTop)")]
    t = simulate(alfred_domain, ENV, plan, GOAL)
    assert t.status is TraceStatus.VALID and t.success and t.first_failure is None and t.graph_ok
    assert [r.status for r in t.steps] == [StepStatus.OK] * 3
    assert t.initial.holds(("hand_empty",)) and not t.steps[0].after.holds(("hand_empty",))
    assert t.steps[0].after.holds(("holding", "Apple")) and t.steps[1].before == t.steps[0].after
    assert t.steps[1].bound.binding.values["s"] == "Microwave"  # the default filled in
    assert t.final.holds(("hot", "Apple")) and not t.final.holds(("holding", "Apple"))
    assert t.goal.holds and t.goal.gc == 1.0


def test_first_failure_and_its_literal(alfred_domain):
    t = simulate(alfred_domain, ENV, [S("PutObject(Apple, CounterTop)"), S("PickupObject(Knife)")], GOAL)
    assert t.status is TraceStatus.INVALID_STEP and not t.success
    assert t.first_failure.index == 0 and t.first_failure.status is StepStatus.UNMET_PRECONDITION
    assert t.failed_literal.predicate == "holding" and t.failed_literal.ground(t.steps[0].bound.binding.values) == (
        "holding", "Apple")
    assert t.steps[0].after.holds(("in", "Apple", "CounterTop"))  # the effects still apply: later errors show
    assert t.steps[1].ok and t.goal.unmet == (GoalAtom(("hot", "Apple")),) and t.goal.gc == 0.5


def test_repair_assumes_unmet_preconditions(alfred_domain):
    plan = [S("PutObject(Apple, CounterTop)"), S("PickupObject(Knife)")]
    plain, repaired = simulate(alfred_domain, ENV, plan), simulate(alfred_domain, ENV, plan, repair=True)
    assert plain.steps[1].ok and repaired.steps[1].ok
    assert [r.unmet for r in plain.steps] == [r.unmet for r in repaired.steps]  # counted the same


def test_step_statuses(alfred_domain):
    t = simulate(alfred_domain, ENV, [S("Fly(Apple)"), S("PickupObject(Apple, Knife)"), S("PickupObject(Apple)"),
                                      S("PutObject(Apple, Sofa)")])
    assert [r.status for r in t.steps] == [StepStatus.UNKNOWN_SUBTASK, StepStatus.ARITY, StepStatus.OK,
                                           StepStatus.ABSENT_OBJECT]
    assert t.steps[3].absent == ("r",) and not t.steps[3].unmet and not t.graph_ok
    assert t.steps[0].edge is False and t.steps[1].edge is None  # after an unknown step the edge is unchecked
    assert t.goal is None and t.status is TraceStatus.INVALID_STEP


def test_goal_unmet_status(alfred_domain):
    t = simulate(alfred_domain, ENV, [S("PickupObject(Apple)")], GOAL)
    assert t.executable and t.status is TraceStatus.GOAL_UNMET and t.goal.achieved == 0


def test_edge_is_recorded_not_enforced(alfred_domain):
    t = simulate(alfred_domain, ENV, [S("PickupObject(Apple)"), S("PickupObject(Knife)")])
    assert t.steps[1].edge is False and not t.graph_ok
    assert t.steps[1].status is StepStatus.UNMET_PRECONDITION  # the hand is full: a state error as well


def test_incremental_steps_equal_the_replay(alfred_domain):
    plan = [S("PickupObject(Knife)"), S("SliceObject(Tomato)"), S("PutObject(Knife, CounterTop)"),
            S("PickupObject(TomatoSliced)")]
    sim = Simulator(alfred_domain, ENV)
    cur, results = sim.start(), []
    for s in plan:
        cur, r = sim.step(cur, s)
        results.append(r)
    assert tuple(results) == simulate(alfred_domain, ENV, plan).steps
    assert cur.state == sim.advance(plan).state and cur.index == 4


def test_next_steps_are_exactly_the_valid_continuations(alfred_domain):
    """Every step the next-step set offers verifies valid after the prefix; every other ground step does not."""
    sim = Simulator(alfred_domain, ENV)
    everything = [g.step for gs in sim._ground.values() for g in gs]
    rng = random.Random(0)
    cur, prefix = sim.start(), []
    for _ in range(6):
        offered = set(sim.executable(cur))
        assert offered, prefix
        for s in everything:
            assert verify_steps(alfred_domain, [*prefix, s], ENV).valid == (s in offered), (prefix, s)
        assert sim.executable_names(cur) == {s.action for s in offered}
        pick = rng.choice(sorted(offered, key=Step.text))
        cur, _ = sim.step(cur, pick)
        prefix.append(pick)
    assert set(next_steps(alfred_domain, ENV, prefix)) == set(sim.executable(cur))


def test_next_steps_at_start_and_with_the_hand_full(alfred_domain):
    start = next_steps(alfred_domain, ENV, [])
    assert S("PickupObject(Apple)") in start and not any(s.action == "PutObject" for s in start)
    held = next_steps(alfred_domain, ENV, [S("PickupObject(Apple)")])
    assert Step("PutObject", ("Apple", "CounterTop")) in held and Step("HeatObject", ("Apple", "Microwave")) in held
    assert not any(s.action == "PickupObject" for s in held)
