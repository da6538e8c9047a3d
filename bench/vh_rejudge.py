"""Judge the plans of a VirtualHome report again, in the simulator as it is now: what a change to grounding or
execution does to the same plans, without planning again (the recorded planning seconds are kept).

    python bench/vh_rejudge.py out/vh_salvage_alone out/vh_rejudged [--domain domains/virtualhome.gt]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from compiler.atomic import OutputError
from graphthink.datasets.virtualhome import load_tasks
from graphthink.domain import load_domain, resource
from graphthink.eval.judge import judge
from graphthink.eval.report import write_virtualhome_report
from graphthink.plan import Step


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("report", help="a report directory of `graphthink eval --env virtualhome` (results.json)")
    ap.add_argument("out", help="the new report directory")
    ap.add_argument("--domain", default="domains/virtualhome.gt")
    args = ap.parse_args(argv)
    path = Path(args.report) / "results.json"
    try:
        recorded = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as err:
        print(f"vh_rejudge: error: {path}: {err}", file=sys.stderr)
        return 2
    domain = load_domain(str(resource(args.domain)))
    tasks = {t.id: t for t in load_tasks()}
    problem = report_problem(recorded, tasks)
    if problem is not None:
        print(f"vh_rejudge: error: {path}: not a `graphthink eval --env virtualhome` report of these tasks "
              f"({problem}); make one with `graphthink eval --env virtualhome --report DIR`", file=sys.stderr)
        return 2
    results, changed = {}, []
    for name, variant in recorded.items():
        out = []
        for old in variant["judgements"]:
            steps = [s for s in map(Step.parse, old["plan"]) if s is not None]
            err = f"{old['error']}: {old['message']}" if not steps and old["error"] else ""  # why there was no plan
            new = judge(domain, tasks[old["id"]], steps, old["seconds"], error=err)
            if new.success != old["success"]:
                changed.append(f"{name}: {old['id']} {old['success']} -> {new.success}")
            out.append(new)
        results[name] = out
    try:
        write_virtualhome_report(Path(args.out), results)
    except OutputError as err:
        print(f"vh_rejudge: error: {err}", file=sys.stderr)
        return 2
    print("\n".join(changed) or "no judgement changed")
    return 0


JUDGEMENT_KEYS = ("id", "plan", "message", "error", "seconds", "success")


def report_problem(recorded: object, tasks: dict) -> str | None:
    """What keeps `recorded` (a results.json) from being judged again, or None."""
    if not isinstance(recorded, dict) or not recorded:
        return "expected an object of planner variants"
    for name, variant in recorded.items():
        judgements = variant.get("judgements") if isinstance(variant, dict) else None
        if not isinstance(judgements, list):
            return f"variant {name!r} has no list of judgements"
        for old in judgements:
            if not isinstance(old, dict) or any(k not in old for k in JUDGEMENT_KEYS):
                return f"a judgement of {name!r} lacks one of {', '.join(JUDGEMENT_KEYS)}"
            if old["id"] not in tasks:
                return f"task {old['id']!r} is not a VirtualHome task"
            if not isinstance(old["plan"], list) or not all(isinstance(s, str) for s in old["plan"]):
                return f"the plan of {old['id']!r} is not a list of steps"
    return None


if __name__ == "__main__":
    sys.exit(main())
