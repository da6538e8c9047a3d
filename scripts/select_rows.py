"""Write the rows of one or more datasets that pass filters on their GT plans and instructions: the slicing rows of
the shipped planner's third SFT stage (`--with-subtask SliceObject --max-horizon 16`) and the candidates and pool
of its GRPO stage (scripts/train_planner.sh).

    python scripts/select_rows.py ROWS.jsonl [ROWS.jsonl ...] OUT.jsonl [--with-subtask NAME] [--max-horizon N]
        [--min-uses PATTERN=N] [--max-uses PATTERN=N] [--instruction-contains TEXT] [--exclude ROWS.jsonl]
        [--every K] [--head N]

A PATTERN is a subtask name (`SliceObject`: its steps are counted) or a step pattern with shell wildcards
(`PickupObject(*Knife*)`: the steps written so are counted). Filters apply to the inputs in order; `--every`
then keeps every K-th row that passed, and `--head` the first N of those.
"""

from __future__ import annotations

import argparse
import sys
from fnmatch import fnmatchcase

from compiler.atomic import OutputError, write_file
from graphthink.datasets.rows import DatasetError, Row, output_problem, read_rows


def step_count(row: Row, pattern: str) -> int:
    """How many GT steps of `row` are the subtask `pattern` (no parenthesis) or match the step pattern."""
    if "(" in pattern:
        return sum(fnmatchcase(step, pattern) for step in row.gt_plan)
    return sum(step.action == pattern for step in row.plan_steps())


def bound(text: str) -> tuple[str, int]:
    """`PATTERN=N` -> (PATTERN, N)."""
    pattern, sep, number = text.rpartition("=")
    if not sep or not pattern or not number.isdigit():
        raise argparse.ArgumentTypeError(f"expected PATTERN=N (e.g. SliceObject=2), found {text!r}")
    return pattern, int(number)


def positive(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number of at least 1, found {text!r}")
    return int(text)


def keeps(row: Row, args: argparse.Namespace, excluded: set[str]) -> bool:
    """Whether `row` passes every filter of `args` (the sampling options aside)."""
    if args.max_horizon is not None and row.horizon > args.max_horizon:
        return False
    if any(step_count(row, pattern) < n for pattern, n in args.min_uses):
        return False
    if any(step_count(row, pattern) > n for pattern, n in args.max_uses):
        return False
    if args.instruction_contains is not None and args.instruction_contains.lower() not in row.instruction.lower():
        return False
    return row.instruction not in excluded


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rows", nargs="+", help="input datasets (JSONL)")
    ap.add_argument("out")
    ap.add_argument("--with-subtask", default=None, help="keep rows whose GT plan has a step of this subtask")
    ap.add_argument("--max-horizon", type=int, default=None, help="keep rows of at most this many subtasks")
    ap.add_argument("--min-uses", type=bound, action="append", default=[], metavar="PATTERN=N",
                    help="keep rows with at least N steps matching PATTERN (repeatable)")
    ap.add_argument("--max-uses", type=bound, action="append", default=[], metavar="PATTERN=N",
                    help="keep rows with at most N steps matching PATTERN (repeatable)")
    ap.add_argument("--instruction-contains", default=None, help="keep rows whose instruction has this text (any case)")
    ap.add_argument("--exclude", action="append", default=[], metavar="ROWS.jsonl",
                    help="drop rows whose instruction is one of this dataset's (repeatable)")
    ap.add_argument("--every", type=positive, default=1, help="keep every K-th row that passes (default 1)")
    ap.add_argument("--head", type=positive, default=None, help="keep at most the first N rows")
    args = ap.parse_args(argv)
    if args.with_subtask is not None:
        args.min_uses.append((args.with_subtask, 1))
    for source in args.rows + args.exclude:
        problem = output_problem(args.out, source)
        if problem is not None:
            print(f"select_rows: error: {problem}", file=sys.stderr)
            return 2
    try:
        rows = [row for source in args.rows for row in read_rows(source)]
        excluded = {row.instruction for source in args.exclude for row in read_rows(source)}
    except DatasetError as err:
        print(f"select_rows: error: {err}", file=sys.stderr)
        return 2
    kept = [row for row in rows if keeps(row, args, excluded)][:: args.every][: args.head]
    if not kept:
        used = sorted({s.action for r in rows for s in r.plan_steps()})
        print(f"select_rows: error: {', '.join(args.rows)}: no row passes the filters; "
              f"their plans use: {', '.join(used) or 'no subtask'}", file=sys.stderr)
        return 2
    try:
        write_file(args.out, "".join(r.model_dump_json() + "\n" for r in kept))
    except OutputError as err:
        print(f"select_rows: error: {err}", file=sys.stderr)
        return 2
    print(f"{len(kept)} of {len(rows)} rows kept: written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
