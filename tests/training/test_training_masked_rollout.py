"""GRPO's samples under the planner's decoding mask (training/masked_rollout.py): every sampled plan that ends is
valid at node, edge and state level in its row's scene, a completion ends in the EOS token TRL looks for, and
`graphthink train --sample-under state_aware` runs TRL's GRPOTrainer on those samples."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import pytest

from graphthink.cli import main
from graphthink.datasets import generate, spec_for
from graphthink.datasets.rows import write_rows
from graphthink.domain import load_domain
from graphthink.models import PLANNER_DIR
from graphthink.plan import parse_completion
from graphthink.planner.verify import verify_steps
from graphthink.training.config import TrainConfig
from graphthink.training.data import prompt_text
from graphthink.training.masked_rollout import MaskedRollout

ROOT = Path(__file__).resolve().parents[2]
needs_planner = pytest.mark.skipif(not (PLANNER_DIR / "adapter_config.json").is_file(),
                                   reason="no trained planner in models/")


def test_sample_under_needs_the_whole_answer():
    with pytest.raises(ValueError, match="assistant_prefix"):
        TrainConfig(sample_under="state_aware", assistant_prefix="<think>")
    assert TrainConfig(sample_under="graph").sample_under == "graph"


def test_rollout_refuses_a_prompt_no_row_builds():
    domain = load_domain(str(ROOT / "domains" / "alfred.gt"))
    rows = [r.model_dump() for r in generate(spec_for("train"), n=2, seed=3, progress=False)]
    rollout = MaskedRollout(domain, rows, "compact", True, "state_aware")
    with pytest.raises(KeyError, match="no training row builds"):
        rollout.constraint([{"role": "user", "content": "Heat a bread."}])


def test_sample_under_flag_on_a_prefilled_config_is_a_one_line_error(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    out = tmp_path / "grpo"
    assert main(["train", "--config", "configs/cpu_smoke.yaml", "--dataset", "x.jsonl",
                 "--sample-under", "state_aware", "--output", str(out)]) != 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "configs/cpu_smoke.yaml: --sample-under state_aware: sample_under needs assistant_prefix" in err
    assert not out.exists()


def test_a_scene_without_a_plan_is_sampled_freely():
    domain = load_domain(str(ROOT / "domains" / "alfred.gt"))
    row = {"instruction": "Wait.", "env_objects": {}, "gt_plan": []}
    rollout = MaskedRollout(domain, [row], "compact", True, "state_aware")
    assert rollout.constraint([{"role": "user", "content": prompt_text(domain, row, "compact")}]) is None


@pytest.mark.slow
@needs_planner
def test_masked_samples_are_valid_plans_in_their_rows_scene():
    from graphthink.models import load_causal_lm

    domain = load_domain(str(ROOT / "domains" / "alfred.gt"))
    rows = [r.model_dump() for r in generate(spec_for("train"), n=3, seed=11, progress=False)]
    model, tok = load_causal_lm(str(PLANNER_DIR))
    rows_of = [row for row in rows for _ in range(2)]  # two samples a row, as TRL's groups repeat a prompt
    prompts = [[{"role": "user", "content": prompt_text(domain, row, "compact")}] for row in rows_of]
    trainer = SimpleNamespace(accelerator=SimpleNamespace(unwrap_model=lambda m: m), model_wrapped=model,
                              processing_class=tok, max_completion_length=160, temperature=1.5)
    model.train()
    out = MaskedRollout(domain, rows, "compact", True, "state_aware", seed=1)(prompts, trainer)
    assert model.training  # the rollout samples in eval mode and gives the model back as it was
    assert len(out["completion_ids"]) == len(out["prompt_ids"]) == len(prompts)
    ended = 0
    for row, ids in zip(rows_of, out["completion_ids"], strict=True):
        if ids[-1] != tok.eos_token_id:
            continue
        ended += 1
        parsed = parse_completion(tok.decode(ids, skip_special_tokens=True))
        assert parsed.ok, parsed.detail
        verification = verify_steps(domain, parsed.steps, row["env_objects"])
        assert verification.valid, [e.to_dict() for e in verification.errors]
    assert ended >= len(prompts) // 2


@pytest.mark.slow
@needs_planner
def test_grpo_step_on_masked_samples(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    calls = []
    sample = MaskedRollout.__call__
    monkeypatch.setattr(MaskedRollout, "__call__", lambda self, p, t: calls.append(len(p)) or sample(self, p, t))
    data = tmp_path / "rows.jsonl"
    write_rows(data, generate(spec_for("train"), n=4, seed=5, progress=False))
    out = tmp_path / "grpo"
    assert main(["train", "--config", "configs/cpu_smoke_planner.yaml", "--dataset", str(data),
                 "--sample-under", "state_aware", "--output", str(out)]) == 0
    logged = [r for r in map(json.loads, (out / "metrics.jsonl").read_text().splitlines()) if "reward" in r]
    assert len(logged) == 1
    assert calls == [4]  # one batch: the step's 4 samples (1 prompt x 4 generations) came from the masked rollout
    # every sampled step names a scene object and follows a task-graph edge
    assert logged[0]["rewards/r_node/mean"] == pytest.approx(1.0)
    assert logged[0]["rewards/r_edge/mean"] == pytest.approx(1.0)
    assert json.loads((out / "train_config.json").read_text())["sample_under"] == "state_aware"
    assert (out / "adapter" / "adapter_model.safetensors").is_file()
