"""Planner success rates: strategies x {unconstrained, constrained} x {without, with verification}.

Success is the one judge's (graphthink.eval.judge, as `graphthink eval`): graph verification, then the GT plan
(defaults written out) or, in place of the paper's LLM judge, a plan whose every step runs and reaches the goal
(in the ALFRED world too where it can run the plan). "Without verification" is the first attempt of the same
run, "with" the result of the verify -> feedback -> correct loop (at most 3 generations).

    python -m graphthink.planner.evaluate --dataset valid_unseen=FILE --dataset long=FILE --out RESULTS.json
    python -m graphthink.planner.evaluate table RESULTS.json ...      # the markdown table
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
from pathlib import Path

from compiler.atomic import check_file_replaceable, json_object_with, write_file
from graphthink.domain import load_domain, resource, row_domain
from graphthink.eval.judge import Judgement, judge
from graphthink.eval.judge import summarize as summarize_judgements
from graphthink.planner.backends import Backend
from graphthink.planner.core import Planner, PlanResult
from graphthink.planner.prompting import load_examples
from graphthink.planner.verify import Level, Verification
from gtdomain.ir import Domain
from gtdomain.prompts import STRATEGIES


def record(domain: Domain, row: dict, v: Verification, seconds: float = 0.0, iterations: int = 0) -> dict:
    """The one judge's verdict (graphthink.eval.judge) on a verified output, with the verifier's own findings."""
    j = judge(domain, row, list(v.steps), seconds, iterations, parse_ok=v.ok(Level.PARSE))
    return {**j.to_json(), "valid": v.valid, "steps": len(v.steps), "errors": sorted({e.kind.value for e in v.errors})}


def evaluate(backend: Backend, rows: list[dict], strategy: str, constrained: bool, examples=None,
             batch_size: int = 8, max_new_tokens: int = 160, progress: bool = True) -> list[dict]:
    from tqdm import tqdm

    by_domain: dict[str, list[int]] = {}
    for i, row in enumerate(rows):
        by_domain.setdefault(row_domain(row), []).append(i)
    out: list[dict] = [{} for _ in rows]
    bar = tqdm(total=len(rows), desc=f"{strategy}/{'constrained' if constrained else 'free'}", disable=not progress,
               file=sys.stderr)
    for dom_path, idx in by_domain.items():
        domain = load_domain(resource(dom_path))
        planner = Planner(domain, backend, strategy=strategy, constrained=constrained, examples=examples,
                          max_new_tokens=max_new_tokens)
        for j in range(0, len(idx), batch_size):
            chunk = idx[j:j + batch_size]
            results: list[PlanResult] = planner.plan_many([(rows[i]["instruction"], rows[i]["env_objects"])
                                                           for i in chunk], batch_size=batch_size)
            for i, res in zip(chunk, results, strict=True):
                chosen = next(a for a in reversed(res.attempts) if list(a.verification.steps) == res.plan)
                out[i] = {"id": rows[i].get("id", str(i)), "horizon": rows[i].get("horizon"),
                          "first": record(domain, rows[i], res.first.verification, res.first.seconds, 1),
                          "final": record(domain, rows[i], chosen.verification, res.seconds, res.iterations),
                          "iterations": res.iterations, "seconds": res.seconds,
                          "first_seconds": res.first.seconds, "raw_first": res.raw[0][:400]}
            bar.update(len(chunk))
    bar.close()
    return out


def summarize(records: list[dict]) -> dict:
    """Percentages per stage (first attempt, final plan) from the one judge's summary, plus iterations and time."""
    n = len(records)
    out: dict = {"n": n}
    for stage in ("first", "final"):
        s = summarize_judgements([Judgement.from_json(r[stage]) for r in records])
        out |= {f"gpr_{stage}": 100.0 * s["gpr"], f"sr_{stage}": 100.0 * s["accuracy"],
                f"gt_{stage}": 100.0 * s["gt_match"]}
    return {**out, "iterations": statistics.mean(r["iterations"] for r in records) if n else 0.0,
            "seconds_first": statistics.median(r["first_seconds"] for r in records) if n else 0.0,
            "seconds_final": statistics.median(r["seconds"] for r in records) if n else 0.0}


def table(paths: list[str]) -> str:
    """Markdown: one row per dataset x strategy x decoding x verification, from results JSON files."""
    lines = ["| dataset | strategy | decoding | verification | n | graph pass % | success % | GT exact % | "
             "mean iterations | median s/task |", "|---|---|---|---|---|---|---|---|---|---|"]
    for path in paths:
        for run in json.loads(Path(path).read_text(encoding="utf-8"))["runs"]:
            s = run["summary"]
            for stage, label in (("first", "without"), ("final", "with")):
                iters = 1.0 if stage == "first" else s["iterations"]
                secs = s["seconds_first"] if stage == "first" else s["seconds_final"]
                lines.append(f"| {run['dataset']} | {run['strategy']} | {run['decoding']} | {label} | {s['n']} | "
                             f"{s['gpr_' + stage]:.0f} | {s['sr_' + stage]:.0f} | {s['gt_' + stage]:.0f} | "
                             f"{iters:.2f} | {secs:.1f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["table"]:
        print(table(argv[1:]))
        return 0
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dataset", action="append", required=True, help="NAME=FILE.jsonl (repeatable)")
    ap.add_argument("--limit", type=int, default=None, help="first N rows of each dataset (fixed subsample)")
    ap.add_argument("--strategies", default=",".join(STRATEGIES))
    ap.add_argument("--decoding", default="free,constrained")
    ap.add_argument("--examples", default=None, help="training JSONL for few_shot/rag")
    ap.add_argument("--batch-size", type=int, default=8)
    ap.add_argument("--max-new-tokens", type=int, default=160)
    ap.add_argument("--model", default=None)
    ap.add_argument("--out", required=True, help="results JSON (written atomically)")
    args = ap.parse_args(argv)
    try:  # refused before the model loads
        check_file_replaceable(Path(args.out), lambda f: json_object_with(f, ("model", "runs")),
                               "a planner.evaluate report")
    except OSError as err:
        print(f"planner.evaluate: error: {err}", file=sys.stderr)
        return 1
    from graphthink.planner.backends import TransformersBackend

    backend = TransformersBackend(args.model)
    examples = load_examples(args.examples, limit=5000) if args.examples else None
    report: dict = {"model": backend.model_name, "limit": args.limit, "examples": args.examples, "runs": []}
    for spec in args.dataset:
        name, _, path = spec.partition("=")
        rows = [json.loads(line) for line in Path(path).read_text(encoding="utf-8").splitlines() if line.strip()]
        rows = rows[: args.limit] if args.limit else rows
        for strategy in args.strategies.split(","):
            for decoding in args.decoding.split(","):
                recs = evaluate(backend, rows, strategy, decoding == "constrained", examples, args.batch_size,
                                args.max_new_tokens)
                report["runs"].append({"dataset": name, "file": path, "strategy": strategy, "decoding": decoding,
                                       "summary": summarize(recs), "records": recs})
                try:
                    write_file(args.out, json.dumps(report, indent=1))
                except OSError as err:
                    print(f"planner.evaluate: error: {err}", file=sys.stderr)
                    return 1
                s = report["runs"][-1]["summary"]
                print(f"{name} {strategy} {decoding}: GPR {s['gpr_first']:.0f}->{s['gpr_final']:.0f} "
                      f"SR {s['sr_first']:.0f}->{s['sr_final']:.0f} (n={s['n']})", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
