"""Write the rows of a dataset whose GT plan uses a given subtask and is short enough: the slicing rows of the
shipped planner's third SFT stage (`--with-subtask SliceObject --max-horizon 16`).

    python scripts/select_rows.py ROWS.jsonl OUT.jsonl --with-subtask NAME [--max-horizon N]
"""

from __future__ import annotations

import argparse
import sys

from compiler.atomic import OutputError, write_file
from graphthink.datasets.rows import DatasetError, output_problem, read_rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rows")
    ap.add_argument("out")
    ap.add_argument("--with-subtask", required=True, help="keep rows whose GT plan has a step of this subtask")
    ap.add_argument("--max-horizon", type=int, default=None, help="keep rows of at most this many subtasks")
    args = ap.parse_args(argv)
    problem = output_problem(args.out, args.rows)
    if problem is not None:
        print(f"select_rows: error: {problem}", file=sys.stderr)
        return 2
    try:
        rows = read_rows(args.rows)
    except DatasetError as err:
        print(f"select_rows: error: {err}", file=sys.stderr)
        return 2
    kept = [r for r in rows if any(s.action == args.with_subtask for s in r.plan_steps())
            and (args.max_horizon is None or r.horizon <= args.max_horizon)]
    if not kept:
        used = sorted({s.action for r in rows for s in r.plan_steps()})
        print(f"select_rows: error: {args.rows}: no row uses {args.with_subtask!r} within the horizon; "
              f"its plans use: {', '.join(used) or 'no subtask'}", file=sys.stderr)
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
