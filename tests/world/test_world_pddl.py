"""ALFRED's own semantics as a cross-check: executed traces validated against the corrected alfred.pddl with
unified-planning's sequential plan validator. World and PDDL must agree on success.

The validator takes ~0.3-0.8 s per task here, so this suite validates 2 tasks per type (plus sliced variants
and corrupted plans); bench/world.py validates 100 per type."""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from graphthink.domain import load_domain
from graphthink.envs.alfred import Action, AlfredWorld, floor_plans
from graphthink.envs.alfred.pddl import FIXED_DOMAIN, Validator, translate
from graphthink.envs.alfred.sampling import TASK_TYPES, sample_task
from graphthink.executor import Executor

SHIPPED = Path(__import__("importlib.util").util.find_spec("alfworld").submodule_search_locations[0]) / "data" \
    / "alfred.pddl"


@pytest.fixture(scope="module")
def domain():
    return load_domain()


@pytest.fixture(scope="module")
def validator():
    return Validator()


def values(task, args):
    return {p.name: args.get(p.name, p.default or "") for p in task.params}


def execute(domain, w: AlfredWorld, st, plan=None):
    init = w.copy()
    task = domain.task_by_name[st.task_type]
    res = Executor(w, domain).run_plan(plan if plan is not None else st.plan, task, st.args)
    return init, task, res


def test_shipped_domain_does_not_parse_and_fixed_one_does():
    from unified_planning.io import PDDLReader

    with pytest.raises(SyntaxError):
        PDDLReader().parse_problem(str(SHIPPED))
    p = PDDLReader().parse_problem(str(FIXED_DOMAIN))
    names = {a.name for a in p.actions}
    assert {"pickupobjectfromreceptacleobject", "putobjectinreceptacleobject", "pickupreceptacleobject",
            "putreceptacleobject"} <= names  # movable-receptacle actions restored


def test_changes_file_lists_every_change():
    text = (FIXED_DOMAIN.parent / "alfred_fixed_CHANGES.md").read_text(encoding="utf-8")
    for key in ("SinkBasinType", "`object`", "checked", "exists", "precondition", "distance",
                "PutObjectInReceptacleObject", "ToggleObject", "SliceObject", "canContainObject"):
        assert key in text, key


@pytest.mark.parametrize("task_type", TASK_TYPES)
def test_world_and_pddl_agree_on_oracle_traces(domain, validator, task_type):
    checked = 0
    for k, name in enumerate(floor_plans()[::7]):
        if checked == 2:
            break
        w = AlfredWorld.from_floor_plan(name, k)
        st = sample_task(w, task_type, random.Random(f"{name}|pddl|{task_type}"))
        if st is None:
            continue
        init, task, res = execute(domain, w, st)
        pt = translate(init, [t.feedback for t in res.low_level_trace], task.goal, values(task, st.args))
        ok, why = validator.validate(pt)
        assert res.success and ok, (name, st, why)
        checked += 1
    assert checked == 2


def test_sliced_task_agrees_and_text_path_matches(domain, validator, tmp_path):
    for k, name in enumerate(floor_plans()):
        w = AlfredWorld.from_floor_plan(name, k)
        st = sample_task(w, "pick_heat_then_place_in_recep", random.Random(name), sliced=True)
        if st is not None:
            break
    init, task, res = execute(domain, w, st)
    pt = translate(init, [t.feedback for t in res.low_level_trace], task.goal, values(task, st.args))
    assert res.success and any(a[0] == "SliceObject" for a in pt.plan) and any(a[0] == "HeatObject" for a in pt.plan)
    assert validator.validate(pt) == (True, "")
    assert validator.validate_text(pt, tmp_path) == (True, "")  # the written problem file says the same
    assert "(:goal (or" in (tmp_path / "problem.pddl").read_text()


def test_corrupted_plans_fail_in_both(domain, validator):
    for k, name in enumerate(floor_plans()[:40]):
        w = AlfredWorld.from_floor_plan(name, k)
        st = sample_task(w, "pick_cool_then_place_in_recep", random.Random(name), sliced=False)
        if st is not None:
            break
    for plan in (st.plan[:-1], [st.plan[1], st.plan[0], st.plan[2]]):
        init, task, res = execute(domain, w.copy(), st, list(plan))
        pt = translate(init, [t.feedback for t in res.low_level_trace], task.goal, values(task, st.args))
        ok, why = validator.validate(pt)
        assert not res.success and not ok and why


def test_actions_the_world_refuses_are_inapplicable_in_pddl(domain, validator):
    w = AlfredWorld.from_floor_plan("FloorPlan1", 0)
    init = w.copy()
    fridge = w.instances("Fridge")[0]
    apple = w.instances("Apple")[0]
    w.step(Action("GotoLocation", apple))
    for anc in w.ancestors(apple):
        if w.receptacles[anc].openable:
            w.step(Action("OpenObject", anc))
    w.step(Action("PickupObject", apple))
    w.step(Action("GotoLocation", fridge))
    refused = w.step(Action("PutObject", apple, fridge))  # the fridge is closed
    tomato = w.instances("Tomato")[0]
    assert not refused.ok
    task = load_domain().task_by_name["pick_and_place_simple"]
    pt = translate(init, w.history, task.goal, {"o": "Apple", "r": "Fridge"}, include_failed=True)
    assert pt.plan[-1][0] == "PutObject"
    ok, why = validator.validate(pt)
    assert not ok and why.startswith("inapplicable_action: putobject(")
    w2 = init.copy()  # slicing while holding an apple, not a knife
    w2.step(Action("GotoLocation", apple))
    for anc in w2.ancestors(apple):
        if w2.receptacles[anc].openable:
            w2.step(Action("OpenObject", anc))
    w2.step(Action("PickupObject", apple))
    w2.step(Action("GotoLocation", tomato))
    for anc in w2.ancestors(tomato):
        if w2.receptacles[anc].openable and anc not in w2.opened:
            w2.step(Action("OpenObject", anc))
    fb = w2.step(Action("SliceObject", tomato))
    assert not fb.ok and fb.message == "not holding a knife"
    pt2 = translate(init, w2.history, task.goal, {"o": "Apple", "r": "Fridge"}, include_failed=True)
    ok2, why2 = validator.validate(pt2)
    assert pt2.plan[-1][0] == "SliceObject" and not ok2 and why2.startswith("inapplicable_action: sliceobject(")
