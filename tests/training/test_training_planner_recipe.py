"""The planner's training recipe on CPU, CI-sized: SFT learns (loss falls, the adapter loads into the planner)
and GRPO from the shipped adapter sees learning signal (its sampled plans' rewards differ) on composed tasks, as the
recipe's GRPO pool is: on single train-split tasks the shipped planner's four plans can all be right."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from graphthink.cli import main
from graphthink.datasets import generate, spec_for
from graphthink.datasets.compose import generate_composed
from graphthink.datasets.rows import write_rows
from graphthink.models import PLANNER_DIR

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def train_rows(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("data") / "train.jsonl"
    write_rows(path, generate(spec_for("train"), n=16, seed=5, progress=False))
    return path


@pytest.mark.slow
def test_sft_smoke_learns_and_loads(tmp_path, train_rows):
    config = tmp_path / "sft.json"
    config.write_text(json.dumps({"stage": "sft", "prompt": "compact", "torch_threads": 1,
                                  "lora": {"r": 8, "alpha": 16, "dropout": 0.0},
                                  "sft": {"max_steps": 4, "per_device_train_batch_size": 4, "learning_rate": 2e-3,
                                          "logging_steps": 1, "save_strategy": "no", "bf16": False}}))
    out = tmp_path / "sft"
    assert main(["train", "--config", str(config), "--dataset", str(train_rows), "--output", str(out)]) == 0
    losses = [r["loss"] for r in map(json.loads, (out / "metrics.jsonl").read_text().splitlines()) if "loss" in r]
    assert len(losses) == 4 and losses[-1] < losses[0]
    card = json.loads((out / "adapter" / "graphthink.json").read_text())
    assert card["prompt"] == "compact" and card["stage"] == "sft" and card["steps"] == 4
    assert (out / "loss_curve.png").read_bytes()[:4] == b"\x89PNG"

    from graphthink.models import default_strategy, load_causal_lm

    model, _ = load_causal_lm(str(out / "adapter"))
    assert not any("lora" in n for n, _ in model.named_parameters())
    assert default_strategy(str(out / "adapter")) == "compact"


@pytest.fixture(scope="module")
def composed_rows(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("data") / "composed.jsonl"
    write_rows(path, generate_composed(4, seed=7, parts=(2,), progress=False, chain=0.6, fuse=0.5, double=0.4,
                                       slice_say=0.7))
    return path


@pytest.mark.slow
@pytest.mark.skipif(not (PLANNER_DIR / "adapter_config.json").is_file(), reason="no trained planner in models/")
def test_grpo_smoke_from_the_planner_has_reward_variance(tmp_path, composed_rows, monkeypatch):
    monkeypatch.chdir(ROOT)
    out = tmp_path / "grpo"
    assert main(["train", "--config", "configs/cpu_smoke_planner.yaml", "--dataset", str(composed_rows),
                 "--output", str(out)]) == 0
    logged = [r for r in map(json.loads, (out / "metrics.jsonl").read_text().splitlines()) if "reward" in r]
    assert logged and logged[0]["reward_std"] > 0  # GRPO's advantages are non-zero: there is something to learn
    assert (out / "adapter" / "adapter_model.safetensors").is_file()
