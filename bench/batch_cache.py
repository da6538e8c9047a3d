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

MODES = ("in place, prefix shared", "in place, prefix copied", "DynamicCache, prefix copied")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--n", type=int, default=48, help="rows (one batch)")
    ap.add_argument("--model", default="base", help="planner, base or a directory")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)

    from transformers import DynamicCache

    import graphthink.planner.batch_cache as batch_cache
    from graphthink.models import default_strategy
    from graphthink.planner.backends import TransformersBackend
    from graphthink.planner.evaluate import evaluate

    rows = [json.loads(x) for x in Path(args.dataset).read_text().splitlines() if x.strip()][: args.n]
    backend = TransformersBackend(None if args.model == "planner" else args.model, threads=args.threads)
    strategy = default_strategy(args.model)
    in_place = batch_cache.roomy_cache
    seconds: dict[str, list[float]] = {m: [] for m in MODES}
    plans: dict[str, list] = {}
    for mode in (*MODES, MODES[0]):
        batch_cache.roomy_cache = DynamicCache if mode.startswith("DynamicCache") else in_place
        backend.model.config._attn_implementation = batch_cache.ATTENTION if "shared" in mode else "sdpa"
        t0 = time.perf_counter()
        recs = evaluate(backend, rows, strategy, constrained=True, batch_size=len(rows), progress=False)
        seconds[mode].append(time.perf_counter() - t0)
        plans.setdefault(mode, [r["raw_first"] for r in recs])
        print(f"{mode}: {seconds[mode][-1]:.1f} s", file=sys.stderr, flush=True)
    batch_cache.roomy_cache = in_place
    batch_cache.use_shared_prefix_attention(backend.model)
    slow = seconds[MODES[-1]][0]
    print(f"{len(rows)} rows of {args.dataset}, model {args.model} ({strategy} prompt, constrained), one batch, "
          f"{args.threads} torch threads\n")
    print("| KV cache | s for the rows | s/plan | speed-up | same plans as DynamicCache |\n|---|---|---|---|---|")
    for mode in reversed(MODES):
        s = min(seconds[mode])
        print(f"| {mode} | {s:.1f} | {s / len(rows):.2f} | {slow / s:.2f}x | "
              f"{sum(a == b for a, b in zip(plans[mode], plans[MODES[-1]], strict=True))}/{len(rows)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
