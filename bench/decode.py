"""Decoding speed of the planner, side by side in one run: unconstrained vs graph-constrained (with and without
jump-forward) vs state-aware, one plan at a time (latency) and batched (evaluation throughput).

For each long-horizon task with a GT plan of 7-12 subtasks the modes alternate on the same prompt (the planner's
own prompt for the model: compact for the shipped planner). The model writes its own plan in every mode; the
table gives new tokens, forward passes, decode tokens/s, seconds per plan and the mask cost per generated token
(constrained seconds minus unconstrained seconds, over the tokens, on tasks where both wrote the same plan).
Batched: all tasks in one `plan_many` call per mode, seconds per plan.

A second table holds the decoding engine side by side on the same tasks, in the planner's state-aware mode:
transformers' own forward, the fused engine (graphthink.planner.fastlm) with bf16 weights, and the fused engine
with int8 weight-only one-token steps, each at 1 and 2 torch threads; it says how many plans equal the
transformers-forward plan.

    python bench/decode.py --dataset data/generated/long_horizon.jsonl --n 12 [--model planner] [--out FILE.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")

MODES = {"unconstrained": dict(constrained=False), "graph + jump-forward": dict(constrained=True, jump=True),
         "graph, no jump": dict(constrained=True, jump=False), "state-aware + jump": dict(state_aware=True, jump=True)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dataset", required=True, help="JSONL rows with instruction, env_objects, gt_plan")
    ap.add_argument("--n", type=int, default=12)
    ap.add_argument("--model", default=None, help="planner (default), base or a directory")
    ap.add_argument("--dtype", default="auto")
    ap.add_argument("--batch", type=int, default=12, help="batch size of the batched runs")
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)

    from tqdm import tqdm

    from graphthink.domain import REPO_ROOT, load_domain
    from graphthink.models import default_strategy
    from graphthink.planner import Planner
    from graphthink.planner.backends import TransformersBackend

    rows = [json.loads(x) for x in Path(args.dataset).read_text().splitlines() if x.strip()]
    rows = [r for r in rows if 7 <= len(r["gt_plan"]) <= 12][: args.n]
    if not rows:
        print(f"{args.dataset}: no rows with 7-12-subtask GT plans", file=sys.stderr)
        return 1
    domain = load_domain(REPO_ROOT / rows[0].get("domain", "domains/alfred.gt"))
    backend = TransformersBackend(args.model, dtype=args.dtype)
    strategy = default_strategy(args.model)
    planners = {m: Planner(domain, backend, strategy=strategy, constrained=o.get("constrained", False),
                           state_aware=o.get("state_aware", False), verify=False, max_new_tokens=200)
                for m, o in MODES.items()}
    tasks = [(r["instruction"], r["env_objects"]) for r in rows]
    planners["unconstrained"].plan(*tasks[0])  # warm-up: weights, token texts, one grammar
    planners["state-aware + jump"].plan(*tasks[0])
    stats: dict[str, list] = {m: [] for m in MODES}
    plans: dict[str, list] = {m: [] for m in MODES}
    for task in tqdm(tasks, desc="tasks", file=sys.stderr):
        for mode, planner in planners.items():
            backend.jump_forward = MODES[mode].get("jump", True)
            res = planner.plan(*task)
            stats[mode].append(backend.last_stats[-1])
            plans[mode].append([s.text() for s in res.plan])
    backend.jump_forward = True
    batched = {}
    for mode, planner in planners.items():
        t0 = time.perf_counter()
        planner.plan_many(tasks, batch_size=args.batch)
        batched[mode] = (time.perf_counter() - t0) / len(tasks)

    engines = _engine_table(backend, planners["state-aware + jump"], tasks)
    base = stats["unconstrained"]
    lines = [f"tasks: {len(rows)} long-horizon rows (GT plans of {min(len(r['gt_plan']) for r in rows)}-"
             f"{max(len(r['gt_plan']) for r in rows)} subtasks), model {args.model or 'planner'} ({strategy} "
             f"prompt), dtype {args.dtype}, torch threads 1; batched: {args.batch} tasks per call", "",
             "| mode | new tokens (median) | forced | forward passes | decode tokens/s | s/plan (median) | "
             "s/plan (p90) | mask ms/token | same plan as unconstrained | batched s/plan |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    summary = {}
    for mode, ss in stats.items():
        secs = sorted(s.seconds for s in ss)
        same = [i for i in range(len(ss)) if plans[mode][i] == plans["unconstrained"][i]]
        costs = [(ss[i].seconds - base[i].seconds) / max(ss[i].new_tokens, 1) for i in same]
        mask_ms = 1000 * statistics.median(costs) if costs and mode != "unconstrained" else 0.0
        summary[mode] = {"tokens": statistics.median(s.new_tokens for s in ss),
                         "forced": statistics.median(s.forced_tokens for s in ss),
                         "passes": statistics.median(s.forward_passes for s in ss),
                         "tokens_per_s": statistics.median(s.decode_tokens_per_second for s in ss),
                         "seconds_per_plan": statistics.median(secs), "p90": secs[int(0.9 * (len(secs) - 1))],
                         "mask_ms_per_token": mask_ms, "same_plan": len(same), "batched_seconds_per_plan":
                             batched[mode]}
        m = summary[mode]
        lines.append(f"| {mode} | {m['tokens']:.0f} | {m['forced']:.0f} | {m['passes']:.0f} | "
                     f"{m['tokens_per_s']:.1f} | {m['seconds_per_plan']:.2f} | {m['p90']:.2f} | "
                     f"{mask_ms:.1f} | {len(same)}/{len(ss)} | {batched[mode]:.2f} |")
    lines += ["", "| engine (state-aware + jump) | threads | s/plan (median) | s/plan (p90) | ms/forward pass | "
                  "same plan as transformers forward |", "|---|---|---|---|---|---|"]
    for e in engines:
        lines.append(f"| {e['engine']} | {e['threads']} | {e['seconds_per_plan']:.2f} | {e['p90']:.2f} | "
                     f"{e['ms_per_pass']:.1f} | {e['same_plan']}/{len(tasks)} |")
    print("\n".join(lines))
    if args.out:
        Path(args.out).write_text(json.dumps({"summary": summary, "engines": engines, "rows": [r["id"] for r in rows],
                                              "plans": plans}, indent=1))
    return 0


def _engine_table(backend, planner, tasks) -> list[dict]:
    """The same planner and tasks through each decoding engine and thread count (one warm-up plan each)."""
    import torch

    from graphthink.planner.fastlm import FastLlama

    engines = {"transformers forward": None}
    if FastLlama.supports(backend.model):
        engines["fused, bf16"] = FastLlama(backend.model, int8=False)
        engines["fused, int8 short passes"] = FastLlama(backend.model, int8=True)
    kept, out, reference = backend.engine, [], None
    for threads in (1, 2):
        torch.set_num_threads(threads)
        for name, engine in engines.items():
            backend.use_engine(engine)
            planner.plan(*tasks[0])
            secs, passes, plans = [], [], []
            for task in tasks:
                res = planner.plan(*task)
                st = backend.last_stats[-1]
                secs.append(st.seconds)
                passes.append(1000 * (st.seconds - st.prefill_seconds) / max(st.forward_passes - 1, 1))
                plans.append([s.text() for s in res.plan])
            reference = reference or plans
            secs.sort()
            out.append({"engine": name, "threads": threads, "seconds_per_plan": statistics.median(secs),
                        "p90": secs[int(0.9 * (len(secs) - 1))], "ms_per_pass": statistics.median(passes),
                        "same_plan": sum(a == b for a, b in zip(plans, reference, strict=True))})
    torch.set_num_threads(1)
    backend.use_engine(kept)
    return out


if __name__ == "__main__":
    sys.exit(main())
