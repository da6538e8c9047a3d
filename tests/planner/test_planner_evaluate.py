"""The planner evaluation: success = graph pass and (GT match or state-valid goal reached)."""

from __future__ import annotations

from graphthink.plan import Step, format_answer
from graphthink.planner import ScriptedBackend
from graphthink.planner.evaluate import evaluate, summarize

ROW = {"id": "t0", "domain": "domains/alfred.gt", "task_type": "pick_heat_then_place_in_recep",
       "instruction": "Put a hot apple on the counter.", "horizon": 3, "task_args": {"o": "Apple", "r": "CounterTop"},
       "env_objects": {"obj": ["Apple", "Knife"], "rec": ["CounterTop", "Microwave"], "mov": [], "spec": ["Microwave"]},
       "gt_plan": ["PickupObject(Apple)", "HeatObject(Apple, Microwave)", "PutObject(Apple, CounterTop)"]}


def answer(*steps: str) -> str:
    return format_answer([Step.parse(s) for s in steps])


def test_success_needs_graph_pass_and_gt_or_goal():
    outputs = [answer("PickupObject(Apple)", "HeatObject(Apple)", "PutObject(Apple, CounterTop)"),  # GT (defaults)
               answer("GotoLocation(Microwave)", "PickupObject(Apple)", "HeatObject(Apple)",
                      "PutObject(Apple, CounterTop)"),  # not GT, reaches the goal
               answer("PickupObject(Apple)", "PutObject(Apple, CounterTop)"),  # valid, goal not reached
               answer("PickupObject(Apple)", "PickupObject(Knife)")]  # graph error
    recs = []
    for out in outputs:
        backend = ScriptedBackend([out])
        recs += evaluate(backend, [ROW], "task_graph", False, progress=False)
    assert [r["first"]["success"] for r in recs] == [True, True, False, False]
    assert [r["first"]["gt_match"] for r in recs] == [True, False, False, False]
    assert [r["first"]["graph_ok"] for r in recs] == [True, True, True, False]
    s = summarize(recs)
    assert s["n"] == 4 and s["sr_first"] == 50.0 and s["gpr_first"] == 75.0
