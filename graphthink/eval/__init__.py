"""Evaluation harness: planners (oracle, task-graph search, LLM) over a dataset -> metrics, report, plots.

    from graphthink.eval import evaluate, make_planner, results, write_report
    judgements = evaluate(domain, rows, make_planner("search", domain))
    write_report("out/", results({"search": judgements}, {"dataset": "long_horizon.jsonl"}))
"""

from graphthink.eval.judge import Judgement, judge, summarize
from graphthink.eval.metrics import Fidelity, fidelity
from graphthink.eval.planners import OraclePlanner, Planner, PlanResult, SearchPlanner, TaskPlanner, make_planner
from graphthink.eval.report import results, write_report
from graphthink.eval.runner import evaluate

__all__ = ["Fidelity", "Judgement", "OraclePlanner", "PlanResult", "Planner", "SearchPlanner", "TaskPlanner",
           "evaluate", "fidelity", "judge", "make_planner", "results", "summarize", "write_report"]
