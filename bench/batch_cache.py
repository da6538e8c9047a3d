"""The batched decoder's KV cache side by side in one run: transformers' DynamicCache (each appended token
concatenates the layer's whole cache; the shared prompt prefix copied to every row), graphthink's in-place cache
with the prefix still copied to every row, and the in-place cache with the prefix stored once and read once per
step by the shared-prefix attention (graphthink.planner.batch_cache).

The same rows go through the evaluation harness (`graphthink.planner.evaluate.evaluate`) in one batch per mode, the
shipped mode first and last (so no side runs cold); the table gives seconds for the rows, the ratio to
DynamicCache and whether every plan came back the same.

    python bench/batch_cache.py --dataset data/generated/alfred_valid_unseen.jsonl --n 48 --model base
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")

MODES = {"in place, prefix shared": "shared", "in place, prefix copied": "in_place",
         "DynamicCache, prefix copied": "dynamic"}  # the table's name -> TransformersBackend(batch_cache=...)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--n", type=int, default=48, help="rows (one batch)")
    ap.add_argument("--model", default="base", help="planner, base or a directory")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)

    from graphthink.models import default_strategy
    from graphthink.planner.backends import TransformersBackend
    from graphthink.planner.evaluate import evaluate

    rows = [json.loads(x) for x in Path(args.dataset).read_text().splitlines() if x.strip()][: args.n]
    model = None if args.model == "planner" else args.model
    backends = {m: TransformersBackend(model, threads=args.threads, batch_cache=c) for m, c in MODES.items()}
    strategy = default_strategy(args.model)
    names = list(MODES)
    seconds: dict[str, list[float]] = {m: [] for m in names}
    plans: dict[str, list] = {}
    for mode in (*names, names[0]):
        t0 = time.perf_counter()
        recs = evaluate(backends[mode], rows, strategy, constrained=True, batch_size=len(rows), progress=False)
        seconds[mode].append(time.perf_counter() - t0)
        plans.setdefault(mode, [r["raw_first"] for r in recs])
        print(f"{mode}: {seconds[mode][-1]:.1f} s", file=sys.stderr, flush=True)
    slow = seconds[names[-1]][0]
    print(f"{len(rows)} rows of {args.dataset}, model {args.model} ({strategy} prompt, constrained), one batch, "
          f"{args.threads} torch threads\n")
    print("| KV cache | s for the rows | s/plan | speed-up | same plans as DynamicCache |\n|---|---|---|---|---|")
    for mode in reversed(names):
        s = min(seconds[mode])
        print(f"| {mode} | {s:.1f} | {s / len(rows):.2f} | {slow / s:.2f}x | "
              f"{sum(a == b for a, b in zip(plans[mode], plans[names[-1]], strict=True))}/{len(rows)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
