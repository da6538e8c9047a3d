"""Planner success of a (trained) model on a fixed subsample: the before/after check of a GRPO run.

Uses the planner (graphthink.planner: task-graph prompt, greedy decoding) and its success judge (graph
verification, then GT match or a state-valid plan that reaches the goal). Verification feedback is off, as in
the paper's GRPO ablations ("we remove validation feedback to isolate training effects"). Also reports the
mean rewards of the same greedy outputs.

    python -m graphthink.training.evaluate --model runs/grpo30/model --dataset VALID.jsonl --limit 50 --out R.json
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from compiler.atomic import check_file_replaceable, json_object_with, write_file
from graphthink.rewards import COMPONENTS, RewardScorer
from gtdomain.ir import Domain


def _prefilled_outputs(domain: Domain, model: str | None, rows: list[dict], prefix: str, max_new_tokens: int,
                       batch_size: int) -> list[str]:
    """Greedy outputs with the answer prefilled after the assistant header (the training condition), each cut at
    the planner's stop text and returned with the prefix in front."""
    import torch
    from tqdm import tqdm

    from graphthink.models import load_causal_lm
    from graphthink.planner.backends import STOP_TEXT
    from graphthink.planner.prompting import PromptBuilder

    lm, tok = load_causal_lm(model)
    builder = PromptBuilder(domain, "task_graph")
    outs = []
    for i in tqdm(range(0, len(rows), batch_size), desc="planning (prefilled)", unit="batch", file=sys.stderr):
        chats = [[{"role": "user", "content": builder.build(r["instruction"], r["env_objects"])}]
                 for r in rows[i:i + batch_size]]
        texts = [tok.apply_chat_template(c, add_generation_prompt=True, tokenize=False) + prefix for c in chats]
        enc = tok(texts, return_tensors="pt", padding=True, padding_side="left", add_special_tokens=False)
        with torch.no_grad():
            gen = lm.generate(**enc, max_new_tokens=max_new_tokens, do_sample=False, pad_token_id=tok.pad_token_id)
        for row in gen[:, enc["input_ids"].shape[1]:]:
            text = prefix + tok.decode(row, skip_special_tokens=True)
            cut = text.find(STOP_TEXT)
            outs.append(text[:cut + len(STOP_TEXT)] if cut >= 0 else text)
    return outs


def evaluate_model(domain: Domain, model: str | None, rows: list[dict], max_new_tokens: int = 128,
                   batch_size: int = 8, assistant_prefix: str = "") -> dict:
    """{"summary": {...}, "records": [...]} for `model` (None: the bundled base model) on `rows`: the planner's
    first attempt, or with `assistant_prefix` greedy outputs from the prefilled prompt, judged the same way."""
    from graphthink.plan import parse_completion
    from graphthink.planner.evaluate import record
    from graphthink.planner.verify import Level, verify_completion

    if assistant_prefix:
        raws = _prefilled_outputs(domain, model, rows, assistant_prefix, max_new_tokens, batch_size)
    else:
        from tqdm import tqdm

        from graphthink.planner.backends import TransformersBackend
        from graphthink.planner.core import Planner

        planner = Planner(domain, TransformersBackend(model), strategy="task_graph", verify=False,
                          max_new_tokens=max_new_tokens)
        raws = []
        for i in tqdm(range(0, len(rows), batch_size), desc="planning", unit="batch", file=sys.stderr):
            chunk = rows[i:i + batch_size]
            raws += [res.raw[0] for res in planner.plan_many([(r["instruction"], r["env_objects"]) for r in chunk],
                                                             batch_size=batch_size)]
    scorer = RewardScorer(domain)
    rewards = scorer.score_batch(raws, [r["env_objects"] for r in rows], [r["gt_plan"] for r in rows],
                                 [r.get("critical") for r in rows], [r.get("task_type") for r in rows])
    records = []
    for row, raw, rw in zip(rows, raws, rewards, strict=True):
        ver = verify_completion(domain, parse_completion(raw), row["env_objects"])
        records.append({"id": row.get("id"), "task_type": row.get("task_type"), **record(domain, row, ver),
                        "parse_ok": ver.ok(Level.PARSE), "rewards": dict(zip(COMPONENTS, rw, strict=True)),
                        "raw": raw[:400]})
    n = len(records)

    def pct(key: str) -> float:
        return round(100.0 * sum(bool(r[key]) for r in records) / n, 1) if n else 0.0

    summary = {"model": model or "smollm2-135m-instruct (base)", "prefill": assistant_prefix, "n": n,
               "success": pct("success"), "graph_pass": pct("graph_ok"), "gt_match": pct("gt_match"),
               "parse_ok": pct("parse_ok"),
               **{f"mean_r_{c}": round(sum(r["rewards"][c] for r in records) / n, 3) if n else 0.0
                  for c in COMPONENTS}}
    summary["mean_r_total"] = round(sum(summary[f"mean_r_{c}"] for c in COMPONENTS), 3)
    return {"summary": summary, "records": records}


def main(argv: list[str] | None = None) -> int:
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    from graphthink.domain import load_domain
    from graphthink.training.data import load_rows

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--model", default=None, help="a local HF model dir (default: the bundled base model)")
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--domain", default=None)
    ap.add_argument("--limit", type=int, default=50, help="the first N rows (a fixed subsample)")
    ap.add_argument("--max-new-tokens", type=int, default=128)
    ap.add_argument("--assistant-prefix", default="", help='prefill the answer (e.g. "<think>"), as in training')
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    out = Path(args.out)
    try:
        check_file_replaceable(out, lambda f: json_object_with(f, ("summary", "records")), "an evaluate report")
        domain = load_domain(args.domain)
        rows = load_rows(args.dataset)[: args.limit]
        report = evaluate_model(domain, args.model, rows, args.max_new_tokens, assistant_prefix=args.assistant_prefix)
    except (OSError, ValueError) as err:
        print(f"evaluate: error: {err}", file=sys.stderr)
        return 1
    try:
        write_file(out, json.dumps(report, indent=1))
    except OSError as err:
        print(f"evaluate: error: {err}", file=sys.stderr)
        return 1
    print(json.dumps(report["summary"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
