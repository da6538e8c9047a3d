"""Training configuration: one YAML or JSON file (configs/*.yaml) validated by pydantic.

`grpo` is passed verbatim to trl.GRPOConfig (so every TRL option is available: num_generations,
max_completion_length, use_vllm, vllm_mode, bf16, gradient_checkpointing, ...); the other keys are ours.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator


class LoraSettings(BaseModel):
    model_config = ConfigDict(extra="forbid")

    r: int = 16
    alpha: int = 32
    dropout: float = 0.05
    target_modules: list[str] | str = "all-linear"
    layers: list[int] | None = None  # adapt only these decoder layers (peft layers_to_transform); None: all.
    # On a CPU, adapting only the top layers keeps the backward pass out of the lower ones.

    @model_validator(mode="after")
    def _layers_need_module_names(self) -> LoraSettings:
        if self.layers is not None and isinstance(self.target_modules, str):
            raise ValueError("lora.layers needs target_modules as a list of module names (peft cannot combine "
                             "layers_to_transform with 'all-linear')")
        return self


class TrainConfig(BaseModel):
    """What `graphthink train` reads. `lora: null` means a full fine-tune."""

    model_config = ConfigDict(extra="forbid")

    stage: Literal["sft", "grpo"] = "grpo"
    model: str | None = None  # None: the bundled SmolLM2-135M-Instruct; else a local HF directory
    # start from this LoRA adapter (an SFT run's adapter/ dir), training it further (GRPO after SFT; warm SFT)
    init_adapter: str | None = None
    dtype: str = "float32"
    lora: LoraSettings | None = Field(default_factory=LoraSettings)
    ablation: str | None = None  # a row of tab:ablation_grpo (graphthink.rewards.ABLATIONS)
    # R_inst mode (graphthink.rewards.INST_MODES); None: the ablation row's (two_stage, the paper's, for full GRPO)
    inst_mode: Literal["two_stage", "critical_only", "gt_only", "goal", "goal_share"] | None = None
    prompt: str | None = None  # strategy; None: compact (SFT), task_graph or zero_shot (GRPO, by ablation row)
    one_shot: bool = True  # include the domain's one-shot example in the task-graph prompt
    examples_k: int = Field(default=3, ge=1, le=8)  # examples a retrieving prompt (compact_rag) shows
    # the trained planner reranks its plan against this many solved training tasks (planner/rerank.py; 0: not);
    # with it or a retrieving prompt, the training rows ship with the adapter (retrieval.jsonl)
    rerank_k: int = Field(default=0, ge=0, le=50)
    # Answer text prefilled after the chat template's assistant header (e.g. "<think>"): small models rarely
    # start the contract by themselves, so without it every sampled completion scores 0 and GRPO sees no signal.
    assistant_prefix: str = ""
    # Score completions up to the first occurrence of this text: the planner stops generating at "</answer>",
    # TRL's generate runs on to EOS or max_completion_length. "" scores the whole completion.
    stop_text: str = "</answer>"
    max_rows: int | None = None  # use the first N dataset rows (after shuffling with `seed`)
    seed: int = 0
    torch_threads: int | None = 1
    stop_after: int | None = None  # end after this step, keeping the learning-rate schedule of max_steps
    # GRPO's samples: TRL's free sampling ("none"), or drawn under the planner's decoding mask, the plan grammar
    # ("graph") or the grammar and each step's type-level preconditions ("state_aware"; training/masked_rollout.py)
    sample_under: Literal["none", "graph", "state_aware"] = "none"
    # VirtualHome: add r_sim, the row's task judged in the simulator (training/sim_reward.py), to the rewards
    simulator_reward: bool = False
    grpo: dict[str, Any] = Field(default_factory=dict)
    sft: dict[str, Any] = Field(default_factory=dict)  # passed verbatim to trl.SFTConfig


    @model_validator(mode="after")
    def _mask_needs_the_whole_answer(self) -> TrainConfig:
        if self.sample_under != "none" and self.assistant_prefix:
            raise ValueError("sample_under needs assistant_prefix \"\": the mask decodes the whole answer from "
                             "its first token")
        return self


def _read(path: Path) -> Any:
    text = path.read_text(encoding="utf-8")
    if path.suffix in (".yaml", ".yml"):
        import yaml

        try:
            return yaml.safe_load(text)
        except yaml.YAMLError as err:
            mark = getattr(err, "problem_mark", None)
            where = f":{mark.line + 1}:{mark.column + 1}" if mark else ""
            raise ValueError(f"{path}{where}: invalid YAML: {getattr(err, 'problem', err)}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise ValueError(f"{path}:{err.lineno}:{err.colno}: invalid JSON: {err.msg}") from None


def load_config(path: str | Path) -> TrainConfig:
    """Read and validate a training config; errors are one line naming the file and the field."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"config not found: {p}")
    data = _read(p)
    if not isinstance(data, dict):
        raise ValueError(f"{p}: a training config must be a mapping")
    try:
        return TrainConfig.model_validate(data)
    except ValidationError as err:
        raise ValueError(f"{p}: {_first_error(err)}") from None


def with_override(config: TrainConfig, source: str | Path, flag: str, **update: Any) -> TrainConfig:
    """`config` with `update` applied, validated as a config file's keys are; an error names `source` and the
    command-line `flag` that set it."""
    try:
        return TrainConfig.model_validate({**config.model_dump(), **update})
    except ValidationError as err:
        raise ValueError(f"{source}: {flag}: {_first_error(err)}") from None


def _first_error(err: ValidationError) -> str:
    """The first complaint as 'field: message', or the message alone from a model-level check (no field)."""
    first = err.errors()[0]
    loc = ".".join(str(x) for x in first["loc"])
    msg = first["msg"].removeprefix("Value error, ")
    return f"{loc}: {msg}" if loc else msg
