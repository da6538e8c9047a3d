"""`graphthink train`: TRL's GRPOTrainer with the task-graph rewards, LoRA (peft) or full fine-tune.

Output directory layout:
  checkpoints/checkpoint-N/   TRL/Trainer checkpoints (resume with --resume); final-adapter/ with LoRA
  metrics.jsonl               every logged metric (rewards per component, loss, KL, lengths, ...)
  reward_curve.png            R_total and the components against the step
  model/                      the final model: full weights (LoRA merged) + tokenizer, loadable by
                              graphthink.models.load_causal_lm(path)
  train_config.json           the resolved configuration
`touch DIR/STOP` ends a run after its current step as if it had reached max_steps.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from graphthink.rewards import ablation_settings, reward_functions
from graphthink.training.config import TrainConfig
from graphthink.training.data import grpo_dataset, load_rows
from graphthink.training.masked_rollout import MaskedRollout
from graphthink.training.metrics import MetricsLog, StopAt, StopFile, plot_rewards
from gtdomain.ir import Domain

# Our defaults for keys the config leaves out (TRL's own defaults apply to everything else).
GRPO_DEFAULTS: dict[str, Any] = {
    "logging_steps": 1,
    "save_strategy": "steps",
    "save_steps": 10,
    "save_total_limit": 2,
    "report_to": "none",
    "remove_unused_columns": False,
    "num_completions_to_print": 0,
}


@dataclass(frozen=True)
class TrainResult:
    output: str
    model_dir: str
    metrics: str
    plot: str | None
    steps: int


def _dtype(name: str):
    import torch

    try:
        return getattr(torch, name)
    except AttributeError:
        raise ValueError(f"unknown dtype {name!r}") from None


def _trainer_class():
    """GRPOTrainer; on a CPU, the policy's log-probs from the model's own logits (bf16 autocast where the CPU
    has it) in place of TRL's fused LM-head kernel.

    TRL scores completions through its fused log-prob kernel, whose vocabulary tiles run in float32 outside
    autocast (two thirds of an SFT step on a CPU, sft.py). Turning on TRL's own `bf16` would wrap the model's
    forward in autocast for generation too, where it is ~50x slower on a CPU. So generation stays float32 and only
    the scoring forward (and its backward) runs under autocast: the same log-probs, `log_softmax(logits / T)` at
    the sampled tokens.
    """
    import torch
    from trl import GRPOTrainer

    from graphthink.models import bf16_supported

    if torch.cuda.is_available():
        return GRPOTrainer
    autocast = bf16_supported()

    class CpuGRPOTrainer(GRPOTrainer):
        def _get_per_token_logps_and_entropies(self, model, input_ids, attention_mask, logits_to_keep,
                                               batch_size=None, compute_entropy=False, compute_aux_loss=False,
                                               **multimodal):
            if any(v is not None for v in multimodal.values()):
                raise ValueError("CpuGRPOTrainer scores text-only policies")
            batch_size = batch_size or input_ids.size(0)
            logps, entropies = [], []
            for start in range(0, input_ids.size(0), batch_size):
                ids = input_ids[start:start + batch_size]
                with torch.autocast("cpu", dtype=torch.bfloat16, enabled=autocast):
                    logits = model(input_ids=ids, attention_mask=attention_mask[start:start + batch_size],
                                   use_cache=False, logits_to_keep=logits_to_keep + 1).logits
                logprobs = torch.log_softmax(logits[:, :-1].float() / self.temperature, dim=-1)
                logps.append(logprobs.gather(-1, ids[:, -logits_to_keep:, None]).squeeze(-1))
                if compute_entropy:
                    entropies.append(-(logprobs.exp() * logprobs).sum(-1))
            return torch.cat(logps), torch.cat(entropies) if compute_entropy else None, None

    return CpuGRPOTrainer


def _latest_checkpoint(ckpt_dir: Path) -> str | None:
    ckpts = sorted(ckpt_dir.glob("checkpoint-*"), key=lambda p: int(p.name.split("-")[-1]))
    return str(ckpts[-1]) if ckpts else None


def _write_model(model, tokenizer, target: Path) -> None:
    """Save a plain HF model dir (LoRA merged into the weights) atomically: temp dir, then rename."""
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".model-", dir=target.parent))
    try:
        if hasattr(model, "merge_and_unload"):
            model = model.merge_and_unload()
        model.save_pretrained(tmp)
        tokenizer.save_pretrained(tmp)
        if target.exists():
            shutil.rmtree(target)
        tmp.rename(target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def train(domain: Domain, dataset: str | Path | list[dict[str, Any]], config: TrainConfig, output: str | Path,
          resume: bool = False, dataset_label: str = "") -> TrainResult:
    """Run GRPO on `dataset` (a JSONL path or its rows) and write checkpoints, metrics, the reward plot and the
    final model; with `config.init_adapter` the SFT adapter is trained further and saved as adapter/."""
    import torch
    from transformers import AutoModelForCausalLM, AutoTokenizer
    from trl import GRPOConfig

    from graphthink.models import resolve_model_dir

    if config.torch_threads is not None:
        torch.set_num_threads(config.torch_threads)
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    out = Path(output)
    ckpt_dir = out / "checkpoints"
    if out.exists() and any(out.iterdir()) and not resume:
        raise FileExistsError(f"{out} is not empty: pass --resume to continue, or choose another --output")
    out.mkdir(parents=True, exist_ok=True)
    settings = ablation_settings(config.ablation)
    strategy = config.prompt or settings["prompt"]

    model_dir = resolve_model_dir(config.model)
    tokenizer = AutoTokenizer.from_pretrained(model_dir)
    if tokenizer.pad_token is None:
        tokenizer.pad_token = tokenizer.eos_token
    rows = dataset if isinstance(dataset, list) else load_rows(dataset)
    dataset_label = dataset_label or str(dataset)
    train_ds = grpo_dataset(domain, rows, strategy, config.one_shot, config.max_rows, config.seed, tokenizer,
                            config.assistant_prefix)
    funcs = reward_functions(domain, config.ablation, completion_prefix=config.assistant_prefix,
                             stop_text=config.stop_text, inst_mode=config.inst_mode)
    if config.simulator_reward:
        from graphthink.training.sim_reward import SimulatorReward

        funcs["r_sim"] = SimulatorReward(domain, prefix=config.assistant_prefix, stop=config.stop_text)
    model = AutoModelForCausalLM.from_pretrained(model_dir, dtype=_dtype(config.dtype))

    peft_config = None
    if config.init_adapter is not None:
        from peft import PeftModel

        model = PeftModel.from_pretrained(model, config.init_adapter, is_trainable=True)
    elif config.lora is not None:
        from peft import LoraConfig

        peft_config = LoraConfig(r=config.lora.r, lora_alpha=config.lora.alpha, lora_dropout=config.lora.dropout,
                                 target_modules=config.lora.target_modules, task_type="CAUSAL_LM",
                                 layers_to_transform=config.lora.layers)

    grpo_args = {**GRPO_DEFAULTS, **config.grpo, "output_dir": str(ckpt_dir), "seed": config.seed}
    args = GRPOConfig(**grpo_args)
    metrics_path = out / "metrics.jsonl"
    (out / "train_config.json").write_text(json.dumps({
        **config.model_dump(), "domain": domain.name, "dataset": dataset_label, "rows": len(train_ds),
        "model": str(model_dir), "prompt": strategy, "ablation": settings["label"], "rewards": list(funcs),
    }, indent=2, default=str), encoding="utf-8")

    callbacks = [MetricsLog(metrics_path), StopFile(out / "STOP"), StopAt(config.stop_after)]
    rollout = None
    if config.sample_under != "none":
        os.environ.setdefault("TRL_EXPERIMENTAL_SILENCE", "1")  # rollout_func is marked experimental in TRL
        rollout = MaskedRollout(domain, rows, strategy, config.one_shot, config.sample_under, config.seed)
    trainer = _trainer_class()(model=model, reward_funcs=list(funcs.values()), args=args, train_dataset=train_ds,
                               processing_class=tokenizer, peft_config=peft_config, callbacks=callbacks,
                               rollout_func=rollout)
    (out / "STOP").unlink(missing_ok=True)
    checkpoint = _latest_checkpoint(ckpt_dir) if resume else None
    trainer.train(resume_from_checkpoint=checkpoint)

    plot = None
    if trainer.accelerator.is_main_process:
        final = trainer.accelerator.unwrap_model(trainer.model)
        if config.init_adapter is not None:
            from graphthink.training.sft import save_adapter

            save_adapter(final, tokenizer, out / "adapter", {
                **config.model_dump(), "stage": "grpo", "domain": domain.name, "dataset": dataset_label,
                "rows": len(train_ds), "prompt": strategy, "steps": trainer.state.global_step,
                "base": "smollm2-135m-instruct" if config.model is None else str(config.model)})
        if peft_config is not None:
            trainer.save_model(str(ckpt_dir / "final-adapter"))
        _write_model(trainer.accelerator.unwrap_model(trainer.model), tokenizer, out / "model")
        if metrics_path.is_file():
            plot = plot_rewards(metrics_path, out / "reward_curve.png",
                                title=f"GRPO on {Path(dataset_label).name} ({settings['label']})")
    return TrainResult(str(out), str(out / "model"), str(metrics_path), plot, trainer.state.global_step)
