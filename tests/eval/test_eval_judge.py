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
