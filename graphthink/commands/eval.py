"""`graphthink eval --dataset FILE --planner oracle|search|llm [--ablation NAME,...] --report DIR`: plan, judge,
run the closed loop under ablations, report. `--env virtualhome` evaluates on the VirtualHome test split."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from graphthink.ablations import ABLATIONS

ENVS = ("alfred", "virtualhome")
MAX_RERANK = 50  # solved tasks a plan is weighed against (each costs one scoring pass of its answer)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("eval", help="evaluate planners on a dataset: SR, GC, GPR, MSR/ASR/WTR/AER, time",
                       description=__doc__)
    p.add_argument("--env", default="alfred", choices=ENVS, help="alfred (a JSONL dataset) or virtualhome")
    p.add_argument("--dataset", default=None, help="JSONL dataset (graphthink dataset ...); --env alfred only")
    p.add_argument("--domain", default=None, help="domain .gt/IR (default: the dataset rows' own domain; "
                   "virtualhome: domains/virtualhome.gt)")
    p.add_argument("--planner", default="oracle",
                   help="comma-separated planners: oracle, search, llm (virtualhome: oracle, llm)")
    p.add_argument("--report", required=True, help="report directory (results.json, report.md, horizon.png); "
                   "an existing directory is replaced only if it is an earlier report")
    p.add_argument("--n", "--limit", dest="n", type=int, default=None,
                   help="evaluate only the first N tasks (virtualhome: a subsample of N test tasks)")
    p.add_argument("--ablation", default=None,
                   help=f"comma-separated closed-loop ablations to run every plan under: {', '.join(ABLATIONS)}")
    p.add_argument("--replanner", default="rule", choices=("rule", "llm"),
                   help="closed loop's replanner: rule-based or the LLM (--backend/--model, --constrained)")
    p.add_argument("--search-mode", default="beam", choices=("beam", "astar"), help="search baseline variant")
    p.add_argument("--beam", type=int, default=4, help="beam width of the search baseline (1 = greedy)")
    p.add_argument("--backend", default=None, help="LLM backend spec (graphthink.planner.make_backend)")
    p.add_argument("--model", default=None, help="LLM model (path or name) for the backend")
    p.add_argument("--strategy", default=None, help="LLM prompting strategy (default: the one the model was "
                   "trained on: compact for the shipped planner, task_graph for --model base)")
    p.add_argument("--constrained", action="store_true", help="LLM: graph-constrained decoding")
    p.add_argument("--state-aware", action="store_true",
                   help="state-aware constrained decoding: only subtasks whose preconditions hold (implies "
                        "--constrained)")
    p.add_argument("--no-verify", action="store_true", help="LLM: no verify -> feedback -> correct loop")
    p.add_argument("--rerank", type=int, default=None, metavar="K",
                   help="virtualhome LLM: weigh the plan against the verified plans of the K most similar solved "
                        "train tasks by the model's likelihood (default: the model card's rerank_k; 0: off)")
    p.add_argument("--dtype", default="auto", choices=("auto", "float32", "bfloat16"),
                   help="LLM weights (local backend; auto: bfloat16 where the CPU has AMX/AVX512-BF16)")
    p.add_argument("--threads", type=int, default=1, help="LLM: torch intra-op threads (default 1)")
    p.add_argument("--batch-size", type=int, default=16,
                   help="LLM: tasks planned per batched generation (and, with --replanner llm, closed-loop "
                        "episodes whose replanner requests share one batched generation)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def _fail(message: str) -> int:
    print(f"graphthink eval: error: {message}", file=sys.stderr)
    return 2


def _names(text: str, known: tuple[str, ...] | dict, what: str) -> tuple[list[str], str | None]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    bad = [n for n in names if n not in known]
    if bad or not names:
        return names, f"unknown {what} '{','.join(bad)}' (choose from: {', '.join(known)})"
    return names, None


def run(args: argparse.Namespace) -> int:
    from compiler.atomic import check_replaceable

    if args.env == "alfred":
        from graphthink.eval.report import is_report_dir

        check_replaceable(Path(args.report), is_report_dir, "an eval report")  # refuse before any work
    if args.threads is not None and args.threads < 1:
        return _fail(f"--threads {args.threads}: must be at least 1")
    if args.env == "virtualhome":
        return _run_virtualhome(args)
    if args.rerank is not None:
        return _fail("--rerank is for --env virtualhome (the ALFRED planners ship no solved tasks to rerank "
                     "against)")
    if args.dataset is None:
        return _fail("--dataset is required with --env alfred")
    if args.replanner != "rule" and not args.ablation:
        return _fail("--replanner applies to the closed loop: give --ablation too")
    ablations: list[str] = []
    if args.ablation is not None:
        ablations, err = _names(args.ablation, ABLATIONS, "ablation")
        if err:
            return _fail(err)

    from graphthink.datasets.rows import check_rows, read_rows
    from graphthink.domain import load_domain, resource
    from graphthink.eval import evaluate, make_planner, results, summarize, write_report
    from graphthink.eval.planners import PLANNERS

    if args.n is not None and args.n < 1:
        return _fail(f"--n {args.n}: must be at least 1 (the number of tasks to evaluate)")
    rows = read_rows(args.dataset)
    if args.n is not None:
        rows = rows[: args.n]
    if not rows:
        return _fail(f"{args.dataset}: the dataset holds no tasks")
    names, err = _names(args.planner, PLANNERS, "planner")
    if err:
        return _fail(err)
    domain_path = args.domain or str(resource(rows[0].domain))
    domain = load_domain(domain_path)
    missing = sorted({r.task_type for r in rows} - set(domain.task_by_name))
    if missing:
        return _fail(f"{domain_path}: no task type {', '.join(missing)}")
    check_rows(domain, rows, args.dataset)
    opts = {"mode": args.search_mode, "width": args.beam, "backend": args.backend, "model": args.model,
            "strategy": args.strategy, "constrained": args.constrained, "verify": not args.no_verify,
            "state_aware": args.state_aware, "dtype": args.dtype, "threads": args.threads}
    runs, backends = {}, []
    for name in names:
        planner = make_planner(name, domain, **opts)
        label = getattr(planner, "name", name)
        if name == "llm":
            backends.append(planner.backend)
        runs[label] = evaluate(domain, rows, planner, progress=not args.quiet, name=label, batch_size=args.batch_size)
    meta = {"dataset": str(args.dataset), "domain": str(args.domain or rows[0].domain), "tasks": len(rows),
            "planners": list(runs)}
    res = results(runs, meta)
    if ablations:
        res["ablations"] = _ablations(args, domain, rows, runs, ablations, backends)
    out = write_report(args.report, res)
    for label, items in runs.items():
        s = summarize(items)
        print(f"{label}: Acc {100 * s['accuracy']:.2f}%  SR {100 * s['sr']:.2f}%  GC {100 * s['gc']:.2f}%  "
              f"GPR {100 * s['gpr']:.2f}%  MSR {100 * s['msr']:.2f}  ASR {100 * s['asr']:.2f}  "
              f"WTR {100 * s['wtr']:.2f}  AER {100 * s['aer']:.2f}  {s['seconds']:.4f} s/plan")
    for label, by_ab in res.get("ablations", {}).get("planners", {}).items():
        for name, a in by_ab.items():
            s = a["summary"]
            print(f"{label} / {name}: SR {100 * s['sr']:.2f}%  GC {100 * s['gc']:.2f}%  "
                  f"replans {s['replans']:.2f}  steps {s['steps']:.1f}")
    print(f"report: {Path(out) / 'report.md'}")
    return 0


def _ablations(args: argparse.Namespace, domain, rows, runs, ablations: list[str], backends: list) -> dict:
    """The closed loop under each ablation; the LLM replanner shares the LLM planner's backend (the same
    --backend/--model, loaded once) and batches its requests over --batch-size episodes."""
    from graphthink.eval.closed_loop import ablation_results, run_ablation

    gen = None
    if args.replanner == "llm":
        from graphthink.planner import make_backend
        from graphthink.replanning.backends import ReplanGenerator

        backend = backends[0] if backends else make_backend(args.backend, args.model, threads=args.threads,
                                                            dtype=args.dtype)
        gen = ReplanGenerator(backend, constrained=args.constrained)
    loops = {label: {name: run_ablation(domain, rows, items, name, gen, progress=not args.quiet, label=label,
                                        batch_size=args.batch_size or 1)
                     for name in ablations} for label, items in runs.items()}
    return ablation_results(loops, args.replanner)


def _run_virtualhome(args: argparse.Namespace) -> int:
    from graphthink.eval.virtualhome import DEFAULT_DOMAIN, VH_PLANNERS

    if args.ablation is not None:
        return _fail("--ablation is not supported with --env virtualhome (the closed loop runs in ALFRED only)")
    if args.replanner != "rule":
        return _fail("--replanner is not supported with --env virtualhome (no closed loop there)")
    if args.dataset is not None:
        return _fail("--dataset is not used with --env virtualhome (it evaluates the VirtualHome task set's "
                     "test split; --limit N subsamples it)")
    if args.n is not None and args.n <= 0:
        return _fail(f"--limit {args.n}: must be positive")
    if args.rerank is not None and not 0 <= args.rerank <= MAX_RERANK:
        return _fail(f"--rerank {args.rerank}: must be 0 (off) to {MAX_RERANK}")
    names, err = _names(args.planner, VH_PLANNERS, "planner for --env virtualhome")
    if err:
        return _fail(err)

    from graphthink.domain import load_domain
    from graphthink.eval import virtualhome
    from graphthink.eval.report import virtualhome_summary

    domain_path = args.domain or DEFAULT_DOMAIN
    domain = load_domain(domain_path)
    if "virtualhome" not in domain.translations:
        return _fail(f"{domain_path}: the domain has no VirtualHome translation (use domains/virtualhome.gt or "
                     "domains/alfred_virtualhome.gt)")
    res = virtualhome.run(domain, names, args.report, args.n, args.backend, args.model, args.strategy,
                          args.constrained, not args.no_verify, progress=not args.quiet,
                          state_aware=args.state_aware, rerank=args.rerank, threads=args.threads)
    for label, js in res.items():
        s = virtualhome_summary(js)
        print(f"{label}: success {s['success']}% (class level {s['class_success']}%)  executable "
              f"{s['executable']}% on {s['tasks']} tasks; plan s median {s['latency_s']['median']} p90 "
              f"{s['latency_s']['p90']}; errors {s['errors']}")
    print(f"report: {Path(args.report) / 'summary.md'}")
    return 0
