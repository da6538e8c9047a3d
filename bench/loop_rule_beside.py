"""The rule replanner beside an LLM-replanner closed-loop report, on the same initial plans: each ablation of the
report is run again with the rule-based replanner on the plans its planner wrote (read from the report, so nothing
is planned again and no model is loaded), and the two are compared task by task.

    python bench/loop_rule_beside.py bench/results/loop_llm_rest/rows-0001-0048 [more reports ...]

One line per report and ablation: the LLM replanner's SR and GC, the rule replanner's, tasks won and lost by the
LLM replanner, outcomes equal (success, GC, replans and low-level steps), and who made the LLM run's decisions.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from types import SimpleNamespace

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compare_runs import compare_loops  # bench/compare_runs.py: the task-by-task comparison


def rule_runs(report: Path) -> list[tuple[str, dict, dict]]:
    """(ablation, the report's runs by task id, the rule replanner's runs by task id) for each of its ablations."""
    from graphthink.datasets.rows import read_rows
    from graphthink.domain import load_domain
    from graphthink.eval.closed_loop import run_ablation

    data = json.loads((report / "results.json").read_text(encoding="utf-8"))
    loops = data.get("ablations", {}).get("planners", {})
    if len(loops) != 1:
        raise ValueError(f"{report}: expected closed-loop runs of one planner, found {sorted(loops)}")
    planner, by_ablation = next(iter(loops.items()))
    plans = {t["id"]: t["plan"] for t in data["planners"][planner]["tasks"]}
    rows = read_rows(data["meta"]["dataset"])
    domain = load_domain(data["meta"]["domain"])
    judged = [SimpleNamespace(plan=plans[r.id]) for r in rows]
    out = []
    for name, run in by_ablation.items():
        rule = run_ablation(domain, rows, judged, name, progress=False)  # type: ignore[arg-type]
        out.append((name, {t["id"]: t for t in run["tasks"]}, {r.id: r.to_json() for r in rule}))
    return out


def line(report: Path, name: str, llm: dict, rule: dict) -> str:
    c = compare_loops(rule, llm)
    calls: dict[str, int] = {}
    for run in llm.values():
        for k, v in run["decisions"].items():
            calls[k] = calls.get(k, 0) + v
    who = ", ".join(f"{k} {v}" for k, v in sorted(calls.items())) or "none"

    def gc(runs: dict) -> float:
        return 100 * sum(float(runs[i]["gc"]) for i in llm) / max(len(llm), 1)

    return (f"{report.name} {name} n {c['tasks']}: LLM SR {c['b']:.2f} GC {gc(llm):.2f}; "
            f"rule SR {c['a']:.2f} GC {gc(rule):.2f}; won {len(c['won'])} lost {len(c['lost'])}; "
            f"outcomes equal {c['same']}/{c['tasks']}; LLM decisions: {who}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reports", nargs="+", type=Path, help="graphthink eval report directories with loop runs")
    args = ap.parse_args(argv)
    for report in args.reports:
        try:
            runs = rule_runs(report)
        except (OSError, ValueError, KeyError) as e:
            print(f"loop_rule_beside.py: error: {e}", file=sys.stderr)
            return 2
        for name, llm, rule in runs:
            print(line(report, name, llm, rule), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
