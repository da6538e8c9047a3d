"""The batched decoder's KV cache side by side in one run: transformers' DynamicCache (every appended token
concatenates the layer's whole cache) against graphthink.planner.batch_cache (appends write in place).

The same rows go through the evaluation harness (`graphthink.planner.evaluate.evaluate`) in one batch per mode,
the in-place cache first and last (so neither side runs cold), and the table gives seconds for the rows, the
ratio, and whether every plan came back the same.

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
    seconds: dict[str, list[float]] = {"in place": [], "DynamicCache": []}
    plans: dict[str, list] = {}
    for mode in ("in place", "DynamicCache", "in place"):
        batch_cache.roomy_cache = in_place if mode == "in place" else DynamicCache
        t0 = time.perf_counter()
        recs = evaluate(backend, rows, strategy, constrained=True, batch_size=len(rows), progress=False)
        seconds[mode].append(time.perf_counter() - t0)
        plans.setdefault(mode, [r["raw_first"] for r in recs])
    batch_cache.roomy_cache = in_place
    fast, slow = min(seconds["in place"]), seconds["DynamicCache"][0]
    print(f"{len(rows)} rows of {args.dataset}, model {args.model} ({strategy} prompt, constrained), one batch, "
          f"{args.threads} torch threads\n")
    print("| KV cache | s for the rows | s/plan |\n|---|---|---|")
    print(f"| DynamicCache (torch.cat per token) | {slow:.1f} | {slow / len(rows):.2f} |")
    print(f"| in place (graphthink.planner.batch_cache) | **{fast:.1f}** | {fast / len(rows):.2f} |")
    print(f"\nratio {slow / fast:.2f}x; same outputs: {plans['in place'] == plans['DynamicCache']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
