"""The one judge: `graphthink eval` and `python -m graphthink.planner.evaluate` agree (they call it)."""

from __future__ import annotations

import json

import pytest

from graphthink.datasets.rows import Row
from graphthink.domain import REPO_ROOT, load_domain
from graphthink.eval import evaluate, judge
from graphthink.eval.judge import ExecutedIn, JudgedBy
from graphthink.plan import Step, format_answer
from graphthink.planner import Planner, ScriptedBackend
from graphthink.planner import evaluate as planner_evaluate

# `graphthink dataset alfred --split valid_unseen`, its first row (the towel starts on the towel holder).
VALID_UNSEEN_0 = json.loads(
    '{"id":"valid_unseen-00000","domain":"domains/alfred.gt","task_type":"pick_and_place_simple",'
    '"floor_plan":"FloorPlan406","seed":2000000,"instruction":"Move a towel to the towel holder.",'
    '"env_objects":{"obj":["Candle","Cloth","HandTowel","Plunger","SoapBar","SoapBottle","SprayBottle",'
    '"ToiletPaper","Towel"],"rec":["BathtubBasin","Cabinet","CounterTop","GarbageCan","HandTowelHolder",'
    '"SinkBasin","Toilet","ToiletPaperHanger","TowelHolder"],"mov":[],"spec":["BathtubBasin","SinkBasin"],'
    '"fixture":["Faucet"]},"gt_plan":["PickupObject(Towel)","PutObject(Towel, TowelHolder)"],'
    '"critical":["PickupObject(Towel)","PutObject(Towel, TowelHolder)"],"goal":[{"predicate":"in",'
    '"args":["Towel","TowelHolder"],"count":1,"positive":true}],"horizon":2,'
    '"task_args":{"o":"Towel","r":"TowelHolder"}}')
CANDLE = [Step("PickupObject", ("Candle",))]  # the constrained bundled model's plan for it


@pytest.fixture(scope="module")
def domain():
    return load_domain(REPO_ROOT / "domains" / "alfred.gt")


def both(domain, steps):
    """(graphthink eval's judgement, planner.evaluate's final record) of a scripted planner's output."""
    answer = format_answer(steps)
    row = Row.model_validate(VALID_UNSEEN_0)
    harness = evaluate(domain, [row], Planner(domain, ScriptedBackend([answer])), progress=False)[0]
    record = planner_evaluate.evaluate(ScriptedBackend([answer]), [VALID_UNSEEN_0], "task_graph", False,
                                       progress=False)[0]["final"]
    return harness, record


def test_valid_unseen_0_wrong_object_fails_in_both(domain):
    """Picking up a candle does not move the towel: the world reports the goal (already true at the start), but
    the plan does not reach it, so both entry points judge it a failure."""
    j, rec = both(domain, CANDLE)
    assert j.graph_ok and not j.gt_match and j.executed_in is ExecutedIn.WORLD and j.sr
    assert not j.success and j.judged_by is JudgedBy.EXECUTION
    assert rec["success"] is False and rec["judged_by"] == "execution" and rec["graph_ok"] is True
    assert {k: v for k, v in rec.items() if k in j.to_json() and k != "seconds" and k != "iterations"} == {
        k: v for k, v in j.to_json().items() if k in rec and k != "seconds" and k != "iterations"}


def test_valid_unseen_0_gt_and_empty(domain):
    gt, rec = both(domain, [Step.parse(s) for s in VALID_UNSEEN_0["gt_plan"]])
    assert gt.success and gt.judged_by is JudgedBy.GT and rec["success"] is True
    empty = judge(domain, Row.model_validate(VALID_UNSEEN_0), [])
    assert not empty.graph_ok and not empty.success and empty.judged_by is JudgedBy.GRAPH


def test_a_format_error_fails_graph_verification(domain):
    row = Row.model_validate(VALID_UNSEEN_0)
    steps = [Step.parse(s) for s in VALID_UNSEEN_0["gt_plan"]]
    assert judge(domain, row, steps).success
    bad = judge(domain, row, steps, parse_ok=False)
    assert not bad.graph_ok and not bad.success and bad.judged_by is JudgedBy.GRAPH


LAUNDRY = [Step("Open", ("washing_machine",)), Step("PickUp", ("soap",)), Step("Put", ("soap", "washing_machine")),
           Step("PickUp", ("clothes_jacket",)), Step("Put", ("clothes_jacket", "washing_machine")),
           Step("Close", ("washing_machine",)), Step("SwitchOn", ("washing_machine",))]


def test_both_environments_are_judged_and_summarized_by_the_one_judge(domain):
    """A VirtualHome plan that washes the clothes, one that puts soap it does not hold, a plan the planner could
    not make, and ALFRED's GT plan: one `judge`, one `summarize`, and every entry point calls them."""
    from dataclasses import replace

    from graphthink.datasets.virtualhome import load_tasks
    from graphthink.eval import runner, virtualhome
    from graphthink.eval.judge import summarize
    from graphthink.eval.report import virtualhome_summary

    vh = load_domain(REPO_ROOT / "domains" / "virtualhome.gt")
    task = next(t for t in load_tasks(["Wash clothes"]) if t.id == "27_2")
    good = judge(vh, task, LAUNDRY)
    bad = judge(vh, task, [Step("Put", ("soap", "washing_machine"))])
    none = judge(vh, task, [], error="unsupported: no subtask of the domain can take the task's objects")
    alfred = judge(domain, Row.model_validate(VALID_UNSEEN_0), [Step.parse(s) for s in VALID_UNSEEN_0["gt_plan"]])
    assert good.success and good.executable and good.judged_by is JudgedBy.EXECUTION and good.gc == 1.0
    assert good.executed_in is ExecutedIn.SIMULATOR and "[SWITCHON] <washing_machine> (1001)" in good.script
    assert not bad.success and not bad.executable and bad.error == "missing_step" and bad.gc < 1.0
    assert not none.success and none.error == "unsupported" and none.executed_in is ExecutedIn.NOTHING
    assert none.judged_by is JudgedBy.GRAPH
    assert alfred.success and alfred.judged_by is JudgedBy.GT and alfred.executed_in is ExecutedIn.WORLD
    assert good.msr is None and alfred.msr == 0.0  # fidelity rates: ALFRED's; VirtualHome reports categories

    s = summarize([good, bad, none, alfred])
    assert s["tasks"] == 4 and s["accuracy"] == 0.5 and s["executable"] == 0.5 and s["msr"] == 0.0
    assert s["errors"] == {"missing_step": 0.25, "unsupported": 0.25}
    row = virtualhome_summary([good, bad, none])
    assert (row["tasks"], row["success"], row["executable"]) == (3, 33.3, 33.3)
    assert row["errors"]["missing_step"] == row["errors"]["unsupported"] == 33.3 and row["errors"]["parsing"] == 0.0
    assert row["by_family"] == {"Wash clothes": 33.3}

    assert runner.judge is virtualhome.judge is planner_evaluate.judge is judge
    harness = virtualhome.evaluate(vh, [task], lambda t: (LAUNDRY, ""), progress=False)[0]
    assert replace(harness, seconds=0.0) == good
