"""One `graphthink eval` report from reports over disjoint slices of one dataset (a full-set run split over
sessions): the tasks of each planner concatenated in the order given, summaries, tables and figure rebuilt.

    python bench/merge_reports.py OUT_DIR REPORT_DIR [REPORT_DIR ...]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from graphthink.eval.judge import Judgement
from graphthink.eval.report import results, write_report


def merge(dirs: list[Path]) -> dict:
    """The merged results (closed-loop ablations are not merged: a report holding them is refused)."""
    parts = [json.loads((d / "results.json").read_text(encoding="utf-8")) for d in dirs]
    names = list(parts[0]["planners"])
    for d, part in zip(dirs, parts, strict=True):
        if list(part["planners"]) != names:
            raise ValueError(f"{d}/results.json: planners {list(part['planners'])}, expected {names}")
        if "ablations" in part:
            raise ValueError(f"{d}/results.json: holds closed-loop ablations, which are not merged")
    runs = {n: [Judgement.from_json(t) for part in parts for t in part["planners"][n]["tasks"]] for n in names}
    ids = [j.id for j in runs[names[0]]]
    if len(set(ids)) != len(ids):
        raise ValueError("the reports share tasks: merge reports over disjoint slices only")
    datasets = list(dict.fromkeys(str(part["meta"].get("dataset", "?")) for part in parts))
    meta = {**parts[0]["meta"], "dataset": " + ".join(datasets), "tasks": len(ids),
            "merged_from": [str(d) for d in dirs]}
    return results(runs, meta)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path, help="the merged report's directory")
    ap.add_argument("reports", nargs="+", type=Path, help="--report directories of `graphthink eval`")
    args = ap.parse_args(argv)
    try:
        out = write_report(args.out, merge(args.reports))
    except (OSError, ValueError, KeyError) as exc:
        print(f"merge_reports: {exc}", file=sys.stderr)
        return 2
    print(f"report: {out / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
