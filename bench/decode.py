"""Constrained vs unconstrained decoding speed with the bundled model, side by side in one run.

For each long-horizon task (GT plan of 7-12 subtasks) and the task-graph prompt, three generations alternate:
unconstrained (exactly as many new tokens as the GT answer has: no early stop), constrained with jump-forward
over forced text, and constrained without jump-forward (the cost of the grammar masks alone). Constrained plans
are forced to the GT plan's length (grammar min_steps = max_steps = len(GT)), so the latency is that of a
7-12-subtask plan.

    python bench/decode.py --dataset FILE.jsonl --n 5 [--out bench/results/decode.json]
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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dataset", required=True, help="long-horizon JSONL (rows with instruction, env_objects, gt_plan)")
    ap.add_argument("--n", type=int, default=5)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)

    from tqdm import tqdm

    from compiler.backends.decoding import plan_grammar
    from graphthink.domain import REPO_ROOT, load_domain
    from graphthink.plan import Step, format_answer
    from graphthink.planner.backends import TransformersBackend
    from graphthink.planner.prompting import PromptBuilder

    rows = [json.loads(x) for x in Path(args.dataset).read_text().splitlines() if x.strip()]
    rows = [r for r in rows if 7 <= len(r["gt_plan"]) <= 12][: args.n]
    if not rows:
        print(f"{args.dataset}: no rows with 7-12-subtask GT plans", file=sys.stderr)
        return 1
    backend = TransformersBackend(contract_prefix=None)  # unconstrained runs its whole budget: no early stop
    modes = {"unconstrained": (None, True), "constrained+jump": ("g", True), "constrained, no jump": ("g", False)}
    stats: dict[str, list] = {m: [] for m in modes}
    compile_s: list[float] = []
    for row in tqdm(rows, desc="tasks", file=sys.stderr):
        domain = load_domain(REPO_ROOT / row.get("domain", "domains/alfred.gt"))
        prompt = PromptBuilder(domain, "task_graph").build(row["instruction"], row["env_objects"])
        k = len(row["gt_plan"])
        grammar = plan_grammar(domain, row["env_objects"], think="empty", min_steps=k, max_steps=k)
        budget = len(backend.tok.encode(format_answer([Step.parse(s) for s in row["gt_plan"]])))
        t0 = time.perf_counter()
        backend._compiled(grammar)  # compile outside the timed generations (reported separately)
        compile_s.append(time.perf_counter() - t0)
        backend.generate([prompt], 4)  # warm the prefix cache so every mode starts from the same cached prompt
        for mode, (g, jump) in modes.items():
            backend.jump_forward = jump
            backend.generate([prompt], budget if g is None else 4 * budget, constraint=grammar if g else None)
            stats[mode].append(backend.last_stats[-1])
    base = statistics.median(s.decode_tokens_per_second for s in stats["unconstrained"])
    lines = [f"tasks: {len(rows)} (GT plans of {min(len(r['gt_plan']) for r in rows)}-"
             f"{max(len(r['gt_plan']) for r in rows)} subtasks), torch threads: 1, "
             f"grammar compile (xgrammar, median): {1000 * statistics.median(compile_s):.0f} ms",
             "", "| mode | new tokens (median) | forced | forward passes | decode tokens/s | ratio | s/plan (median) |",
             "|---|---|---|---|---|---|---|"]
    summary = {}
    for mode, ss in stats.items():
        tps = statistics.median(s.decode_tokens_per_second for s in ss)
        sec = statistics.median(s.seconds for s in ss)
        summary[mode] = {"tokens": statistics.median(s.new_tokens for s in ss), "tokens_per_s": tps,
                         "ratio": tps / base, "seconds_per_plan": sec,
                         "forced": statistics.median(s.forced_tokens for s in ss),
                         "passes": statistics.median(s.forward_passes for s in ss)}
        m = summary[mode]
        lines.append(f"| {mode} | {m['tokens']:.0f} | {m['forced']:.0f} | {m['passes']:.0f} | {tps:.1f} | "
                     f"{m['ratio']:.2f}x | {sec:.2f} |")
    print("\n".join(lines))
    if args.out:
        Path(args.out).write_text(json.dumps({"summary": summary, "rows": [r["id"] for r in rows],
                                              "compile_seconds": compile_s,
                                              "raw": {m: [s.__dict__ for s in ss] for m, ss in stats.items()}},
                                             indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
