"""Write the candidate rows the planner plans wrong: the GRPO pool of the shipped planner's GRPO stage
(graphthink.training.hard_pool; only training-side rows go in, composed from train scenes).

    python scripts/grpo_hard_pool.py CANDIDATES.jsonl OUT.jsonl [--model DIR] [--batch-size 48] [--max-horizon 13]
"""

from __future__ import annotations

import argparse
import sys

from compiler.atomic import OutputError, write_file
from graphthink.datasets.rows import DatasetError, output_problem, read_rows
from graphthink.domain import load_domain, resource
from graphthink.eval.planners import make_planner
from graphthink.training.hard_pool import failed_rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("candidates")
    ap.add_argument("out")
    ap.add_argument("--model", default=None, help="planner model (default: the shipped planner)")
    ap.add_argument("--batch-size", type=int, default=48)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--max-horizon", type=int, default=13,
                    help="skip longer candidates: their plans outgrow GRPO's completion budget (default 13)")
    args = ap.parse_args(argv)
    problem = output_problem(args.out, args.candidates)
    if problem is not None:
        print(f"grpo_hard_pool: error: {problem}", file=sys.stderr)
        return 2
    try:
        rows = [r for r in read_rows(args.candidates) if len(r.gt_plan) <= args.max_horizon]
    except DatasetError as err:
        print(f"grpo_hard_pool: error: {err}", file=sys.stderr)
        return 2
    if not rows:
        print(f"grpo_hard_pool: error: {args.candidates}: no task of at most {args.max_horizon} subtasks",
              file=sys.stderr)
        return 2
    domain = load_domain(str(resource(rows[0].domain)))
    # the planner as shipped: state-aware decoding + verification
    planner = make_planner("llm", domain, model=args.model, state_aware=True, verify=True, threads=args.threads)
    hard = [r.model_dump_json() for r in failed_rows(domain, rows, planner, args.batch_size)]
    try:
        write_file(args.out, "".join(line + "\n" for line in hard))
    except OutputError as err:
        print(f"grpo_hard_pool: error: {err}", file=sys.stderr)
        return 2
    print(f"{len(hard)} of {len(rows)} candidates failed: written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
