"""`graphthink eval --dataset FILE --planner oracle|search|llm --report DIR`: plan, judge, report."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("eval", help="evaluate planners on a dataset: SR, GC, GPR, MSR/ASR/WTR/AER, time",
                       description=__doc__)
    p.add_argument("--dataset", required=True, help="JSONL dataset (graphthink dataset ...)")
    p.add_argument("--domain", default=None, help="domain .gt/IR (default: the dataset rows' own domain)")
    p.add_argument("--planner", default="oracle",
                   help="comma-separated planners: oracle, search, llm (one report compares them)")
    p.add_argument("--report", required=True, help="report directory (results.json, report.md, horizon.png)")
    p.add_argument("--n", type=int, default=None, help="evaluate only the first N tasks")
    p.add_argument("--search-mode", default="beam", choices=("beam", "astar"), help="search baseline variant")
    p.add_argument("--beam", type=int, default=4, help="beam width of the search baseline (1 = greedy)")
    p.add_argument("--backend", default=None, help="LLM backend spec (graphthink.planner.make_backend)")
    p.add_argument("--model", default=None, help="LLM model (path or name) for the backend")
    p.add_argument("--strategy", default="task_graph", help="LLM prompting strategy")
    p.add_argument("--constrained", action="store_true", help="LLM: graph-constrained decoding")
    p.add_argument("--no-verify", action="store_true", help="LLM: no verify -> feedback -> correct loop")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from graphthink.datasets.rows import read_rows
    from graphthink.domain import REPO_ROOT, load_domain
    from graphthink.eval import evaluate, make_planner, results, summarize, write_report
    from graphthink.eval.planners import PLANNERS

    rows = read_rows(args.dataset)
    if args.n is not None:
        rows = rows[: max(args.n, 0)]
    if not rows:
        print(f"graphthink eval: error: {args.dataset}: no tasks", file=sys.stderr)
        return 2
    names = [n.strip() for n in args.planner.split(",") if n.strip()]
    bad = [n for n in names if n not in PLANNERS]
    if bad or not names:
        print(f"graphthink eval: error: unknown planner '{','.join(bad)}' (choose from: {', '.join(PLANNERS)})",
              file=sys.stderr)
        return 2
    domain_path = args.domain or str(REPO_ROOT / rows[0].domain)
    domain = load_domain(domain_path)
    missing = sorted({r.task_type for r in rows} - set(domain.task_by_name))
    if missing:
        print(f"graphthink eval: error: {domain_path}: no task type {', '.join(missing)}", file=sys.stderr)
        return 2
    opts = {"mode": args.search_mode, "width": args.beam, "backend": args.backend, "model": args.model,
            "strategy": args.strategy, "constrained": args.constrained, "verify": not args.no_verify}
    runs = {}
    for name in names:
        planner = make_planner(name, domain, **opts)
        label = getattr(planner, "name", name)
        runs[label] = evaluate(domain, rows, planner, progress=not args.quiet, name=label)
    meta = {"dataset": str(args.dataset), "domain": str(domain_path), "tasks": len(rows), "planners": list(runs)}
    out = write_report(args.report, results(runs, meta))
    for label, items in runs.items():
        s = summarize(items)
        print(f"{label}: Acc {100 * s['accuracy']:.2f}%  SR {100 * s['sr']:.2f}%  GC {100 * s['gc']:.2f}%  "
              f"GPR {100 * s['gpr']:.2f}%  MSR {100 * s['msr']:.2f}  ASR {100 * s['asr']:.2f}  "
              f"WTR {100 * s['wtr']:.2f}  AER {100 * s['aer']:.2f}  {s['seconds']:.4f} s/plan")
    print(f"report: {Path(out) / 'report.md'}")
    return 0
