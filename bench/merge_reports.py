"""One `graphthink eval` report from reports over disjoint slices of one dataset (a full-set run split over
sessions): the tasks of each planner, and of each closed-loop ablation, concatenated in the order given;
summaries, tables and figure rebuilt.

    python bench/merge_reports.py OUT_DIR REPORT_DIR [REPORT_DIR ...]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from graphthink.eval.closed_loop import LoopRun, ablation_results
from graphthink.eval.judge import Judgement
from graphthink.eval.report import results, write_report


def merge(dirs: list[Path]) -> dict:
    """The merged results; every report must hold the same planners, and the same closed-loop ablations under the
    same replanner, or none."""
    parts = [json.loads((d / "results.json").read_text(encoding="utf-8")) for d in dirs]
    names, loops = list(parts[0]["planners"]), _loop_layout(parts[0])
    for d, part in zip(dirs, parts, strict=True):
        if list(part["planners"]) != names:
            raise ValueError(f"{d}/results.json: planners {list(part['planners'])}, expected {names}")
        if (layout := _loop_layout(part)) != loops:
            raise ValueError(f"{d}/results.json: {_describe(layout)}, expected {_describe(loops)}: "
                             "merge slices run with the same --ablation and --replanner")
    runs = {n: [Judgement.from_json(t) for part in parts for t in part["planners"][n]["tasks"]] for n in names}
    ids = [j.id for j in runs[names[0]]]
    if len(set(ids)) != len(ids):
        raise ValueError("the reports share tasks: merge reports over disjoint slices only")
    datasets = list(dict.fromkeys(str(part["meta"].get("dataset", "?")) for part in parts))
    meta = {**parts[0]["meta"], "dataset": " + ".join(datasets), "tasks": len(ids),
            "merged_from": [str(d) for d in dirs]}
    merged = results(runs, meta)
    if loops is not None:
        merged["ablations"] = ablation_results(
            {p: {a: [LoopRun(**t) for part in parts for t in part["ablations"]["planners"][p][a]["tasks"]]
                 for a in abls} for p, abls in loops[1].items()}, loops[0])
    return merged


def _describe(layout: tuple[str, dict[str, list[str]]] | None) -> str:
    if layout is None:
        return "no closed-loop ablations"
    return f"closed-loop ablations {sorted({a for abls in layout[1].values() for a in abls})} ({layout[0]} replanner)"


def _loop_layout(part: dict) -> tuple[str, dict[str, list[str]]] | None:
    """(replanner, planner -> ablation names) of a report's closed-loop part, None without one."""
    loops = part.get("ablations")
    return None if loops is None else (loops["replanner"], {p: list(a) for p, a in loops["planners"].items()})


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path, help="the merged report's directory")
    ap.add_argument("reports", nargs="+", type=Path, help="--report directories of `graphthink eval`")
    args = ap.parse_args(argv)
    try:
        out = write_report(args.out, merge(args.reports))
    except (OSError, ValueError, KeyError, TypeError) as exc:
        print(f"merge_reports: {exc}", file=sys.stderr)
        return 2
    print(f"report: {out / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
