"""Markdown tables from `graphthink eval` reports (results.json): one row per report, and per horizon.

    python bench/trained_table.py LABEL=out/trained/valid_unseen [LABEL=DIR ...] [--horizon]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def _row(label: str, s: dict) -> str:
    pct = [f"{100 * s[k]:.2f}" for k in ("accuracy", "sr", "gc", "gpr", "gt_match")]
    return f"| {label} | {s['tasks']} | " + " | ".join(pct) + f" | {s['seconds']:.2f} |"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reports", nargs="+", help="LABEL=DIR (a --report directory)")
    ap.add_argument("--horizon", action="store_true", help="also one table per report by GT-plan length")
    args = ap.parse_args(argv)
    head = "| run | n | Acc % | SR % | GC % | GPR % | GT exact % | s/plan |\n|---|---|---|---|---|---|---|---|"
    lines, by_h = [head], []
    for item in args.reports:
        label, _, path = item.partition("=")
        data = json.loads((Path(path) / "results.json").read_text(encoding="utf-8"))
        for name, planner in data["planners"].items():
            lines.append(_row(f"{label} ({name})", planner["summary"]))
            if args.horizon:
                by_h += ["", f"{label}, by GT-plan length:", "", head.replace("| run |", "| horizon |")]
                by_h += [_row(h, s) for h, s in sorted(planner["by_horizon"].items(), key=lambda kv: int(kv[0]))]
    print("\n".join(lines + by_h))
    return 0


if __name__ == "__main__":
    sys.exit(main())
