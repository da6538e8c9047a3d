"""Benchmark: one SFT step (forward + backward, bf16 autocast where the CPU has it) of the bundled model + a LoRA
adapter, the plain forward over whole rows vs the shared prompt prefix run once (graphthink.training.prefix_loss),
same run, same batch; for the task-graph prompt and the compact prompt.

    python bench/sft_step.py [--rows 4] [--repeats 3] [--threads 2] [--out bench/results/sft_step.md]

Rows: the first `--rows` of the train-split generator (seed 0). Each variant is warmed up once, then timed
`--repeats` times (median); the losses of the two must agree. The shared-prefix variant runs first, and the peak
resident memory of the process is read after each (it only grows). 8 task-graph rows of the plain forward need
more than this machine's 24 GiB (the first run was killed for memory), hence 4 by default.
"""

from __future__ import annotations

import argparse
import contextlib
import platform
import resource
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from graphthink.datasets.generators import generate, spec_for  # noqa: E402
from graphthink.domain import load_domain  # noqa: E402
from graphthink.models import bf16_supported, load_causal_lm  # noqa: E402
from graphthink.training.prefix_loss import prefix_length, shared_prefix_loss  # noqa: E402
from graphthink.training.sft import sft_records  # noqa: E402


def batch_of(tokenizer, domain, rows, strategy: str):
    """A right-padded prompt-completion batch, labels -100 on the prompt and the padding (TRL's collator)."""
    import torch

    ids, labels = [], []
    for rec in sft_records(domain, rows, strategy):
        prompt = tokenizer.apply_chat_template(rec["prompt"], add_generation_prompt=True, tokenize=False)
        p = tokenizer(prompt, add_special_tokens=False)["input_ids"]
        c = tokenizer(rec["completion"][0]["content"], add_special_tokens=False)["input_ids"]
        ids.append(p + c)
        labels.append([-100] * len(p) + c)
    width = max(len(i) for i in ids)
    pad = tokenizer.pad_token_id or 0
    return {"input_ids": torch.tensor([i + [pad] * (width - len(i)) for i in ids]),
            "labels": torch.tensor([lab + [-100] * (width - len(lab)) for lab in labels]),
            "attention_mask": torch.tensor([[1] * len(i) + [0] * (width - len(i)) for i in ids])}


def timed_step(model, batch, shared: bool, repeats: int) -> tuple[float, float]:
    """(median seconds, loss) of forward + backward."""
    import torch

    autocast = torch.autocast("cpu", dtype=torch.bfloat16) if bf16_supported() else contextlib.nullcontext()
    times, loss = [], 0.0
    for i in range(repeats + 1):  # the first run warms up
        model.zero_grad()
        t0 = time.perf_counter()
        with autocast:
            out = shared_prefix_loss(model, batch)[0] if shared else model(**batch, use_cache=False).loss
        out.backward()
        if i:
            times.append(time.perf_counter() - t0)
        loss = float(out.detach())
    return statistics.median(times), loss


def peak_rss_gib() -> float:
    """The process's peak resident memory so far (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20


def main() -> int:
    import torch
    from peft import LoraConfig, get_peft_model

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=4)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    domain = load_domain()
    rows = [r.model_dump() for r in generate(spec_for("train"), args.rows, progress=False)]
    base, tokenizer = load_causal_lm(threads=args.threads)
    model = get_peft_model(base, LoraConfig(r=16, lora_alpha=32, target_modules="all-linear", task_type="CAUSAL_LM"))
    lines = [f"machine: {platform.processor() or platform.machine()}, torch threads {args.threads}, "
             f"bf16 autocast {bf16_supported()}, {args.rows} rows a batch, median of {args.repeats}", "",
             "| prompt | tokens a row (mean) | shared prefix | plain s/step | shared-prefix s/step | speed-up | "
             "peak RSS GiB after shared | after plain | loss plain | loss shared |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for strategy in ("task_graph", "compact"):
        batch = batch_of(tokenizer, domain, rows, strategy)
        mean_len = float(batch["attention_mask"].sum(1).float().mean())
        shared_len = prefix_length(batch["input_ids"], batch["labels"])
        shared_s, shared_loss = timed_step(model, batch, True, args.repeats)
        shared_rss = peak_rss_gib()
        plain_s, plain_loss = timed_step(model, batch, False, args.repeats)
        plain_rss = peak_rss_gib()
        if abs(plain_loss - shared_loss) > 0.02:
            print(f"error: the losses differ ({plain_loss:.4f} vs {shared_loss:.4f})", file=sys.stderr)
            return 1
        lines.append(f"| {strategy} | {mean_len:.0f} | {shared_len} | {plain_s:.2f} | {shared_s:.2f} | "
                     f"{plain_s / shared_s:.2f}x | {shared_rss:.1f} | {plain_rss:.1f} | {plain_loss:.4f} | "
                     f"{shared_loss:.4f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        args.out.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
