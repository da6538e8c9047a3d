"""The executor: oracle plans succeed, corrupted plans fail with the right category, memory, events, budget."""

from __future__ import annotations

import random

import pytest

from graphthink.domain import load_domain
from graphthink.envs.alfred import AlfredWorld, PerceptionNoise, floor_plans
from graphthink.envs.alfred.sampling import TASK_TYPES, SampledTask, sample_task
from graphthink.executor import (
    AFFORDANCE_ERROR,
    BUDGET,
    EFFECT_MISSING,
    HALLUCINATION_ERROR,
    LOW_LEVEL_ERROR,
    MISSING_STEP,
    WRONG_ORDER,
    Executor,
)
from graphthink.plan import Step


@pytest.fixture(scope="module")
def domain():
    return load_domain()


def tasks(task_type: str, n: int, sliced: bool | None = None) -> list[tuple[AlfredWorld, SampledTask]]:
    out = []
    for k, name in enumerate(floor_plans()):
        if len(out) == n:
            break
        w = AlfredWorld.from_floor_plan(name, k % 5)
        st = sample_task(w, task_type, random.Random(f"{name}|{task_type}"), sliced)
        if st is not None:
            out.append((w, st))
    return out


def run(domain, w: AlfredWorld, st: SampledTask, plan=None, **kw):
    return Executor(w, domain, **kw).run_plan(plan if plan is not None else st.plan,
                                              domain.task_by_name[st.task_type], st.args)


@pytest.mark.parametrize("task_type", TASK_TYPES)
def test_oracle_plans_succeed(domain, task_type):
    for sliced in (False, True):
        sample = tasks(task_type, 12, sliced)
        assert sample or sliced, task_type  # no floor plan has both a lamp and a knife
        for w, st in sample:
            res = run(domain, w, st)
            assert res.success, (w.name, st, res.events, res.goal)
            assert res.goal is not None and res.goal.gc == 1.0 and res.failure == ""


def S(text: str) -> Step:
    step = Step.parse(text)
    assert step is not None
    return step


def test_dropped_step_is_a_missing_precondition(domain):
    for w, st in tasks("pick_heat_then_place_in_recep", 10, sliced=False):
        plan = list(st.plan[1:])  # PickupObject dropped
        res = run(domain, w, st, plan)
        assert not res.success and res.failure == MISSING_STEP
        ev = res.events[0]
        assert ev.kind == LOW_LEVEL_ERROR and ev.error == "precondition" and ev.subtask_index == 0
        assert ev.message.startswith(f"not holding {st.args['o']}")
        assert res.unmet == (f"holding({st.args['o']})",)


def test_dropped_knife_put_down_is_a_missing_step(domain):
    for w, st in tasks("pick_and_place_simple", 5, sliced=True):
        plan = [s for s in st.plan if not (s.action == "PutObject" and s.args[0] in ("Knife", "ButterKnife"))]
        res = run(domain, w, st, plan)
        assert res.failure == MISSING_STEP and res.events[0].message.startswith("hand is full")
        assert res.unmet == ("hand_empty",)


def test_swapped_steps_are_a_wrong_order(domain):
    for w, st in tasks("pick_cool_then_place_in_recep", 10, sliced=False):
        plan = [st.plan[1], st.plan[0], *st.plan[2:]]  # CoolObject before PickupObject
        res = run(domain, w, st, plan)
        assert not res.success and res.failure == WRONG_ORDER and res.events[0].subtask_index == 0


def test_wrong_objects_are_affordance_or_hallucination_errors(domain):
    w, st = tasks("pick_heat_then_place_in_recep", 1, sliced=False)[0]
    o = st.args["o"]
    bad_spec = [S(f"PickupObject({o})"), S(f"HeatObject({o}, SinkBasin)"), *st.plan[2:]]
    res = run(domain, w.copy(), st, bad_spec)
    assert res.failure == AFFORDANCE_ERROR and res.events[0].message == "a SinkBasin cannot be opened or closed"
    kitchen = AlfredWorld.from_floor_plan("FloorPlan1", 0)
    cool = domain.task_by_name["pick_cool_then_place_in_recep"]
    res = Executor(kitchen, domain).run_plan(
        [S("PickupObject(Glassbottle)"), S("CoolObject(Glassbottle)"), S("PutObject(Glassbottle, CounterTop)")],
        cool, {"o": "Glassbottle", "r": "CounterTop"})
    assert res.failure == AFFORDANCE_ERROR and res.events[0].kind == EFFECT_MISSING  # ALFRED: not Coolable
    ghost = [S("PickupObject(Banana)"), *st.plan[1:]]
    res = run(domain, w.copy(), st, ghost)
    assert res.failure == HALLUCINATION_ERROR and "no Banana" in res.events[0].message
    w2, st2 = tasks("pick_and_place_simple", 1, sliced=True)[0]
    knife = st2.plan[0].args[0]
    not_sliceable = [S(f"PickupObject({knife})"), S("SliceObject(Mug)")] if "Mug" in w2.counts() else None
    if not_sliceable:
        res = run(domain, w2, st2, not_sliceable)
        assert res.failure == AFFORDANCE_ERROR and res.events[0].message == "a Mug cannot be sliced"


def test_memory_ablation_changes_pick_two(domain):
    sample = tasks("pick_two_obj_and_place", 40, sliced=False)
    with_mem = [run(domain, w.copy(), st).success for w, st in sample]
    without = [run(domain, w.copy(), st, memory=False) for w, st in sample]
    assert all(with_mem)
    assert sum(r.success for r in without) < len(sample) * 0.8
    failed = next(r for r in without if not r.success)
    assert failed.failure == "goal_unmet" and failed.goal is not None and failed.goal.satisfied == 1


def test_memory_reuses_sightings(domain):
    ratios = []
    for w, st in tasks("pick_and_place_with_movable_recep", 15, sliced=False):
        a = run(domain, w.copy(), st)
        b = run(domain, w.copy(), st, memory=False)
        assert a.success and b.success
        ratios.append((a.n_actions, b.n_actions))
    assert sum(a for a, _ in ratios) < sum(b for _, b in ratios)


def test_step_budget_raises_an_event(domain):
    w, st = tasks("pick_and_place_simple", 1, sliced=False)[0]
    res = run(domain, w, st, step_budget=1)
    assert not res.success and res.events[-1].kind == BUDGET and res.n_actions == 1


def test_run_subtask_reports_events_for_a_replanner(domain):
    w = AlfredWorld.from_floor_plan("FloorPlan1", 0)
    ex = Executor(w, domain)
    r = ex.run_subtask(S("PutObject(Apple, CounterTop)"), index=0)
    assert not r.ok and r.event is not None and r.event.kind == LOW_LEVEL_ERROR
    assert r.event.observation.holding is None and ex.events == [r.event]
    assert ex.run_subtask(S("PickupObject(Apple)"), index=1).ok
    r2 = ex.run_subtask(S("PutObject(Apple, CounterTop)"), index=2)
    assert r2.ok and r2.bound["Apple"].startswith("Apple|")
    bad = ex.run_subtask(S("Fly(Apple)"), index=3)
    assert not bad.ok and bad.event is not None and bad.event.kind == "bad_step"


def test_recovery_opens_closed_containers(domain):
    opened = 0
    for w, st in tasks("pick_and_place_simple", 30, sliced=False):
        res = run(domain, w, st)
        assert res.success
        opened += sum(1 for t in res.low_level_trace if t.recovery and t.action.name == "OpenObject")
    assert opened > 0


def test_noisy_perception_is_recovered_by_search(domain):
    ok = 0
    sample = tasks("pick_and_place_simple", 20, sliced=False)
    for w, st in sample:
        noisy = AlfredWorld.from_floor_plan(w.name, w.seed, PerceptionNoise(miss=0.3, wrong_relation=0.2, seed=1))
        ok += run(domain, noisy, st).success
    assert ok >= len(sample) * 0.7


def test_pick_two_drop_and_swap_are_told_apart(domain):
    for w, st in tasks("pick_two_obj_and_place", 5, sliced=False):
        dropped = run(domain, w.copy(), st, list(st.plan[1:]))  # Put, Pickup, Put: one pickup too few
        swapped = run(domain, w.copy(), st, [st.plan[1], st.plan[0], *st.plan[2:]])  # Put, Pickup, Pickup, Put
        assert dropped.failure == MISSING_STEP and swapped.failure == WRONG_ORDER


def test_search_without_opening_containers(domain):
    outcomes = []
    for w, st in tasks("pick_and_place_simple", 30, sliced=False):
        res = run(domain, w, st, search_closed=False)
        assert not any("to look for" in n for r in res.subtasks for n in r.notes)
        outcomes.append(res.failure)
    assert "not_found" in outcomes and "" in outcomes  # objects only in closed containers are not found
