"""Two `graphthink eval` reports on the same tasks, task by task: success of each, tasks won and lost by the
second, plans equal, and the task types that changed (ALFRED reports and `--env virtualhome` reports alike).
With `--ablation NAME` the closed-loop runs of that ablation are compared instead (success of the episode, and
outcomes equal: the same success, GC, replans and low-level steps).

    python bench/compare_runs.py out/shipped-VU out/VU-free [--planner NAME] [--by-type]
    python bench/compare_runs.py out/loop-rule out/loop-llm --ablation no_memory
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path


def tasks(report: Path, planner: str | None) -> dict[str, dict]:
    """The report's judgements by task id (its only planner, or `planner`)."""
    data = json.loads((report / "results.json").read_text(encoding="utf-8"))
    runs = data.get("planners", data)
    if planner is None:
        if len(runs) != 1:
            raise ValueError(f"{report}: planners {sorted(runs)}; pick one with --planner")
        planner = next(iter(runs))
    if planner not in runs:
        raise ValueError(f"{report}: no planner '{planner}' (has {sorted(runs)})")
    run = runs[planner]
    return {t["id"]: t for t in run.get("tasks", run.get("judgements", []))}


def loop_tasks(report: Path, planner: str | None, ablation: str) -> dict[str, dict]:
    """The closed-loop runs of `ablation` by task id (the report's only planner, or `planner`)."""
    data = json.loads((report / "results.json").read_text(encoding="utf-8"))
    runs = data.get("ablations", {}).get("planners", {})
    if not runs:
        raise ValueError(f"{report}: no closed-loop runs (graphthink eval ran without --ablation)")
    if planner is None:
        if len(runs) != 1:
            raise ValueError(f"{report}: closed-loop planners {sorted(runs)}; pick one with --planner")
        planner = next(iter(runs))
    if ablation not in runs.get(planner, {}):
        raise ValueError(f"{report}: no closed-loop run '{ablation}' for planner '{planner}' "
                         f"(has {sorted(runs.get(planner, {}))})")
    return {t["id"]: t for t in runs[planner][ablation]["tasks"]}


def outcome(run: dict) -> tuple:
    return run["success"], run["gc"], run["replans"], run["steps"]


def compare_loops(a: dict[str, dict], b: dict[str, dict]) -> dict:
    shared = [i for i in a if i in b]
    n = len(shared)
    return {"tasks": n, "a": 100 * sum(a[i]["success"] for i in shared) / max(n, 1),
            "b": 100 * sum(b[i]["success"] for i in shared) / max(n, 1),
            "won": [i for i in shared if b[i]["success"] and not a[i]["success"]],
            "lost": [i for i in shared if a[i]["success"] and not b[i]["success"]],
            "same": sum(outcome(a[i]) == outcome(b[i]) for i in shared)}


def compare(a: dict[str, dict], b: dict[str, dict]) -> dict:
    shared = [i for i in a if i in b]
    won = [i for i in shared if b[i]["success"] and not a[i]["success"]]
    lost = [i for i in shared if a[i]["success"] and not b[i]["success"]]
    n = len(shared)
    return {"tasks": n, "a": 100 * sum(a[i]["success"] for i in shared) / max(n, 1),
            "b": 100 * sum(b[i]["success"] for i in shared) / max(n, 1), "won": won, "lost": lost,
            "same_plans": sum(a[i]["plan"] == b[i]["plan"] for i in shared),
            "won_by_type": Counter(b[i]["task_type"] for i in won),
            "lost_by_type": Counter(a[i]["task_type"] for i in lost)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("a", type=Path, help="the reference report directory")
    ap.add_argument("b", type=Path, help="the report compared with it")
    ap.add_argument("--planner", default=None, help="the planner's name in both reports, if they hold several")
    ap.add_argument("--by-type", action="store_true", help="also list the task types won and lost")
    ap.add_argument("--ablation", default=None, help="compare the closed-loop runs of this ablation instead")
    args = ap.parse_args(argv)
    if args.ablation is not None:
        try:
            c = compare_loops(loop_tasks(args.a, args.planner, args.ablation),
                              loop_tasks(args.b, args.planner, args.ablation))
        except (OSError, ValueError, KeyError) as e:
            print(f"compare_runs.py: error: {e}", file=sys.stderr)
            return 2
        print(f"{args.ablation}, {c['tasks']} shared tasks: {args.a} SR {c['a']:.2f} %, {args.b} SR {c['b']:.2f} %; "
              f"won {len(c['won'])}, lost {len(c['lost'])}; outcomes equal {c['same']} / {c['tasks']}")
        return 0
    try:
        c = compare(tasks(args.a, args.planner), tasks(args.b, args.planner))
    except (OSError, ValueError, KeyError) as e:
        print(f"compare_runs.py: error: {e}", file=sys.stderr)
        return 2
    print(f"{c['tasks']} shared tasks: {args.a} {c['a']:.2f} %, {args.b} {c['b']:.2f} %; "
          f"won {len(c['won'])}, lost {len(c['lost'])}; plans equal {c['same_plans']} / {c['tasks']}")
    if args.by_type:
        for label, counts in (("won", c["won_by_type"]), ("lost", c["lost_by_type"])):
            print(f"{label}: " + (", ".join(f"{k} {v}" for k, v in counts.most_common()) or "none"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
