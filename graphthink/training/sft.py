"""`graphthink train --stage sft`: supervised fine-tuning of the planner on GT plans with TRL's SFTTrainer.

Each row becomes a prompt-completion pair: the user turn is the planner's own prompt (PromptBuilder, the strategy
of the config: the same code path as inference), the assistant turn the answer contract of `format_answer`. The
loss is on the completion only. LoRA (peft) by default; bf16 autocast where the CPU supports it.

Output directory: adapter/ (the LoRA adapter + tokenizer, what `--model` and models/ load), checkpoints/,
metrics.jsonl, loss_curve.png, train_config.json.
"""

from __future__ import annotations

import json
import os
import random
import shutil
import tempfile
from pathlib import Path
from typing import Any

from graphthink.domain import load_domain, resource, row_domain
from graphthink.plan import Step, format_answer
from graphthink.planner.prompting import RETRIEVAL_FILE, RETRIEVING, Example, write_examples
from graphthink.replanning.prompt import replan_messages
from graphthink.training.config import TrainConfig
from graphthink.training.data import is_replan_row, prompt_text, retrieved_examples, row_example
from graphthink.training.grpo import TrainResult, _latest_checkpoint
from graphthink.training.metrics import MetricsLog, StopAt, StopFile, plot_loss
from graphthink.training.prefix_loss import shared_prefix_loss
from gtdomain.ir import Domain

SFT_DEFAULTS: dict[str, Any] = {
    "logging_steps": 5,
    "save_strategy": "steps",
    "save_steps": 50,
    "save_total_limit": 1,
    "report_to": "none",
    "completion_only_loss": True,
    "max_length": 512,
    "dataloader_num_workers": 0,
    "gradient_checkpointing": False,  # a 135M model's activations fit; recomputing them costs a third of a step
}


def _trainer_class():
    """SFTTrainer, with the model's own loss in place of TRL's fused LM-head kernel on CPU.

    TRL's fused log-prob kernel (trl/kernels/chunked_logprob.py) runs its vocabulary tiles in float32 outside
    autocast; on a CPU it took two thirds of each step (profiled: 8.1 of 12.5 s). The model's own causal-LM loss
    under bf16 autocast gives the same objective (mean NLL over the completion tokens), and the prompt prefix the
    batch shares runs once (`prefix_loss`: most of a task-graph prompt).
    """
    import torch
    from trl import SFTTrainer

    if torch.cuda.is_available():
        return SFTTrainer

    class CpuSFTTrainer(SFTTrainer):
        def compute_loss(self, model, inputs, return_outputs=False, num_items_in_batch=None):
            loss, outputs = shared_prefix_loss(model, inputs)
            return (loss, outputs) if return_outputs else loss

    return CpuSFTTrainer


def sft_records(domain: Domain | None, rows: list[dict[str, Any]], strategy: str, seed: int = 0,
                max_rows: int | None = None, examples_k: int = 3) -> list[dict[str, Any]]:
    """Conversational prompt-completion records (shuffled with `seed`, the first `max_rows` kept). `domain`
    prompts every row; None prompts each row in its own domain (`row_domain`), as evaluation does, so one run can
    train one adapter on several domains. A replanner row is sent as the replanner sends its prompt
    (`replan_messages`), so one adapter can learn to plan and to replan. A retrieving prompt (compact_rag) shows
    each row its `examples_k` most similar rows of other programs (`retrieved_examples`)."""
    planner_rows = [r for r in rows if not is_replan_row(r)]
    shown = dict(zip(map(id, planner_rows), retrieved_examples(planner_rows, examples_k), strict=True)) \
        if strategy in RETRIEVING else {}
    rows = list(rows)
    random.Random(seed).shuffle(rows)
    if max_rows is not None:
        rows = rows[:max_rows]
    out = []
    for row in rows:
        if is_replan_row(row):
            out.append({"prompt": replan_messages(row["prompt"]),
                        "completion": [{"role": "assistant", "content": row["answer"]}]})
            continue
        steps = [Step.parse(s) if isinstance(s, str) else None for s in row["gt_plan"]]
        if any(s is None for s in steps):
            raise ValueError(f"row {row.get('id', '?')}: gt_plan steps must be texts like 'Action(Arg, ...)'")
        prompt = prompt_text(domain if domain is not None else load_domain(resource(row_domain(row))), row, strategy,
                             examples=shown.get(id(row)))
        out.append({"prompt": [{"role": "user", "content": prompt}],
                    "completion": [{"role": "assistant", "content": format_answer(steps)}]})
    return out


def save_adapter(model, tokenizer, target: Path, card: dict[str, Any], corpus: list[Example] | None = None) -> None:
    """Write the LoRA adapter, tokenizer and training facts to `target` atomically (temp dir, then rename); a
    retrieving prompt's `corpus` (the training rows' instructions and plans) goes beside them as RETRIEVAL_FILE."""
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
    try:
        model.save_pretrained(tmp)
        tokenizer.save_pretrained(tmp)
        (tmp / "graphthink.json").write_text(json.dumps(card, indent=2, default=str), encoding="utf-8")
        if corpus is not None:
            write_examples(tmp / RETRIEVAL_FILE, corpus)
        os.chmod(tmp, 0o755)
        for f in tmp.iterdir():
            os.chmod(f, 0o644)
        if target.exists():
            shutil.rmtree(target)
        tmp.rename(target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def train_sft(domain: Domain | None, rows: list[dict[str, Any]], config: TrainConfig, output: str | Path,
              resume: bool = False, dataset_label: str = "") -> TrainResult:
    """Fine-tune on `rows` and write the adapter, metrics and loss plot under `output` (`domain` None: each row
    prompted in its own domain, see `sft_records`)."""
    import torch
    from datasets import Dataset
    from peft import LoraConfig
    from transformers import AutoModelForCausalLM, AutoTokenizer
    from trl import SFTConfig

    from graphthink.models import DEFAULT_MODEL, bf16_supported, resolve_model_dir

    if config.torch_threads is not None:
        torch.set_num_threads(config.torch_threads)
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    out = Path(output)
    if out.exists() and any(out.iterdir()) and not resume:
        raise FileExistsError(f"{out} is not empty: pass --resume to continue, or choose another --output")
    strategy = config.prompt or "compact"
    # a bad row: nothing written yet
    records = sft_records(domain, rows, strategy, config.seed, config.max_rows, config.examples_k)
    out.mkdir(parents=True, exist_ok=True)
    model_dir = resolve_model_dir(config.model)
    tokenizer = AutoTokenizer.from_pretrained(model_dir)
    if tokenizer.pad_token is None:
        tokenizer.pad_token = tokenizer.eos_token
    model = AutoModelForCausalLM.from_pretrained(model_dir, dtype=torch.float32)
    peft_config = None
    if config.init_adapter is not None:  # warm start: train an earlier adapter further
        from peft import PeftModel

        model = PeftModel.from_pretrained(model, config.init_adapter, is_trainable=True)
    elif config.lora is not None:
        peft_config = LoraConfig(r=config.lora.r, lora_alpha=config.lora.alpha, lora_dropout=config.lora.dropout,
                                 target_modules=config.lora.target_modules, task_type="CAUSAL_LM",
                                 layers_to_transform=config.lora.layers)
    settings = {**SFT_DEFAULTS, "bf16": bf16_supported(), "use_cpu": not torch.cuda.is_available(),
                **config.sft, "output_dir": str(out / "checkpoints"), "seed": config.seed}
    args = SFTConfig(**settings)
    domains = domain.name if domain is not None else " + ".join(sorted({row_domain(r) for r in rows}))
    facts = {**config.model_dump(), "stage": "sft", "domain": domains, "dataset": dataset_label,
             "rows": len(records), "base_model": config.model or f"{DEFAULT_MODEL} (bundled)", "prompt": strategy,
             "sft": settings}
    (out / "train_config.json").write_text(json.dumps(facts, indent=2, default=str), encoding="utf-8")
    metrics_path = out / "metrics.jsonl"
    trainer = _trainer_class()(model=model, args=args, train_dataset=Dataset.from_list(records),
                         processing_class=tokenizer, peft_config=peft_config,
                         callbacks=[MetricsLog(metrics_path), StopFile(out / "STOP"), StopAt(config.stop_after)])
    (out / "STOP").unlink(missing_ok=True)
    checkpoint = _latest_checkpoint(out / "checkpoints") if resume else None
    trainer.train(resume_from_checkpoint=checkpoint)
    final = trainer.accelerator.unwrap_model(trainer.model)
    card = {**facts, "steps": trainer.state.global_step, "base": "smollm2-135m-instruct" if config.model is None
            else str(config.model)}
    corpus = [row_example(r) for r in rows if not is_replan_row(r)] \
        if strategy in RETRIEVING or config.rerank_k else None
    save_adapter(final, tokenizer, out / "adapter", card, corpus)
    plot = plot_loss(metrics_path, out / "loss_curve.png", title=f"SFT on {dataset_label or 'rows'} ({strategy})") \
        if metrics_path.is_file() else None
    return TrainResult(str(out), str(out / "adapter"), str(metrics_path), plot, trainer.state.global_step)
