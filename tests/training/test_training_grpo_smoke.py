"""A real GRPO run on CPU (TRL GRPOTrainer, the bundled model, LoRA): one step, resume to two, and the merged
model loads straight into the planner's loader."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from graphthink.cli import main

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_grpo_smoke_run_resume_and_load(tmp_path, alfred_rows):
    rows = alfred_rows["train"][:8]
    data = tmp_path / "train.jsonl"
    data.write_text("".join(json.dumps(r) + "\n" for r in rows))
    out = tmp_path / "run"
    base = ["train", "--dataset", str(data), "--config", str(ROOT / "configs" / "cpu_smoke.yaml"),
            "--output", str(out)]
    assert main([*base, "--max-steps", "1"]) == 0
    assert (out / "checkpoints" / "checkpoint-1").is_dir()
    assert main([*base, "--max-steps", "2", "--resume"]) == 0

    logged = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    steps = [r["step"] for r in logged if "reward" in r]
    assert steps == [1, 2]
    for r in logged:
        if "reward" in r:
            parts = [r[f"rewards/r_{c}/mean"] for c in ("fmt", "node", "edge", "inst")]
            assert all(0.0 <= p <= 1.0 for p in parts)
            assert r["reward"] == pytest.approx(sum(parts), abs=1e-5)
    assert (out / "reward_curve.png").read_bytes()[:4] == b"\x89PNG"
    cfg = json.loads((out / "train_config.json").read_text())
    assert cfg["rewards"] == ["r_fmt", "r_node", "r_edge", "r_inst"] and cfg["prompt"] == "task_graph"

    from graphthink.models import load_causal_lm

    model, tok = load_causal_lm(str(out / "model"))
    assert not any("lora" in n for n, _ in model.named_parameters())  # merged into plain weights
    ids = tok("Plan:", return_tensors="pt").input_ids
    assert model.generate(ids, max_new_tokens=2, do_sample=False).shape[1] == ids.shape[1] + 2
