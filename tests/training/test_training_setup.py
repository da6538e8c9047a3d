"""Training setup without a model: configs, dataset rows, prompts, generated rows, metrics and plots, CLI errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from graphthink.datasets.generators import split_floor_plans
from graphthink.domain import load_domain
from graphthink.plan import Step, format_answer
from graphthink.rewards import RewardScorer
from graphthink.training.config import load_config
from graphthink.training.data import grpo_dataset, load_rows, prompt_text
from graphthink.training.metrics import plot_rewards, read_metrics

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def domain():
    return load_domain()


@pytest.fixture(scope="module")
def rows(alfred_rows):
    return alfred_rows


def test_shipped_configs_validate_and_build_trl_configs():
    from trl import GRPOConfig

    for name in ("cpu_smoke.yaml", "cpu_smoke.json", "cpu_grpo30.yaml", "gpu_qwen7b.yaml"):
        cfg = load_config(ROOT / "configs" / name)
        kw = dict(cfg.grpo)
        if name.startswith("gpu"):
            assert kw["use_vllm"] is True and kw["bf16"] is True
            kw.update(use_vllm=False, bf16=False, use_cpu=True)  # instantiable on this CPU
        args = GRPOConfig(output_dir="/tmp/unused", **kw)
        assert args.generation_batch_size % args.num_generations == 0
    smoke = load_config(ROOT / "configs" / "cpu_smoke.yaml")
    assert smoke == load_config(ROOT / "configs" / "cpu_smoke.json")
    assert smoke.grpo["bf16"] is False and smoke.grpo["gradient_checkpointing"] is False and smoke.one_shot


@pytest.mark.parametrize(("text", "suffix", "message"), [
    ("grpo: [1, 2\n", ".yaml", r"bad\.yaml:2:1: invalid YAML"),
    ('{"grpo": {', ".json", r"bad\.json:1:\d+: invalid JSON"),
    ("lora: {rank: 8}\n", ".yaml", r"bad\.yaml: lora\.rank: Extra inputs"),
    ("- 1\n", ".yaml", "must be a mapping"),
    ("lora: {layers: [1]}\n", ".yaml", "bad.yaml: lora: lora.layers needs target_modules as a list"),
    ("sample_under: graph\nassistant_prefix: x\n", ".yaml", r"bad\.yaml: sample_under needs assistant_prefix"),
])
def test_bad_configs_are_one_line_errors(tmp_path, text, suffix, message):
    path = tmp_path / f"bad{suffix}"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        load_config(path)


def test_bad_dataset_lines_name_file_and_line(tmp_path):
    path = tmp_path / "rows.jsonl"
    path.write_text('{"instruction": "x", "env_objects": {}, "gt_plan": []}\n{"instruction": \n')
    with pytest.raises(ValueError, match=r"rows\.jsonl:2:\d+: invalid JSON"):
        load_rows(path)
    path.write_text('{"instruction": "x"}\n')
    with pytest.raises(ValueError, match=r"rows\.jsonl:1:1: row lacks env_objects, gt_plan"):
        load_rows(path)
    with pytest.raises(FileNotFoundError):
        load_rows(tmp_path / "missing.jsonl")


def test_generated_rows_follow_the_schema_and_their_gt_scores_full_reward(domain, rows):
    assert rows["train"] and rows["valid_unseen"]
    unseen = {r["floor_plan"] for r in rows["valid_unseen"]}
    assert unseen <= set(split_floor_plans("valid_unseen"))  # ALFRED's unseen scenes
    assert not unseen & {r["floor_plan"] for r in rows["train"]}
    scorer = RewardScorer(domain)
    for row in rows["train"] + rows["valid_unseen"]:
        assert set(row) >= {"id", "task_type", "floor_plan", "instruction", "env_objects", "gt_plan", "critical"}
        gt = format_answer([Step.parse(s) for s in row["gt_plan"]], think="plan")
        assert scorer.score_one(gt, row["env_objects"], row["gt_plan"], row["critical"], row["task_type"]).total == 4


def test_prompts_carry_the_graph_unless_ablated(domain, rows):
    row = rows["train"][0]
    graph = prompt_text(domain, row, "task_graph")
    plain = prompt_text(domain, row, "zero_shot")
    assert "Task graph" in graph and "Example 1" in graph and row["instruction"] in graph
    assert "Task graph" not in plain and row["instruction"] in plain
    assert "Example 1" not in prompt_text(domain, row, "task_graph", one_shot=False)


def test_grpo_dataset_columns_reach_the_rewards(domain, rows):
    ds = grpo_dataset(domain, rows["train"], max_rows=5, seed=1)
    assert len(ds) == 5
    assert set(ds.column_names) == {"prompt", "env_objects", "gt_plan", "critical", "task_type", "goal", "row_id"}
    first = ds[0]
    assert first["prompt"][0]["role"] == "user"
    src = next(r for r in rows["train"] if r["instruction"] in first["prompt"][0]["content"]
               and r["gt_plan"] == first["gt_plan"])
    assert json.loads(first["env_objects"]) == src["env_objects"] and json.loads(first["goal"]) == src["goal"]
    scorer = RewardScorer(domain)
    answer = format_answer([Step.parse(s) for s in first["gt_plan"]])
    assert scorer.totals([answer], [first["env_objects"]], [first["gt_plan"]], [first["critical"]],
                         [first["task_type"]]) == [4.0]


def test_metrics_log_dedups_resumed_steps_and_plots(tmp_path):
    log = tmp_path / "metrics.jsonl"
    lines = [{"step": s, "reward": s / 10, "rewards/r_fmt/mean": 0.5, "rewards/r_edge/mean": s / 20} for s in (1, 2)]
    lines += [{"step": 2, "reward": 0.9, "rewards/r_fmt/mean": 1.0}, {"step": 3, "train_runtime": 1.0}]
    log.write_text("".join(json.dumps(x) + "\n" for x in lines))
    got = read_metrics(log)
    assert [r["step"] for r in got] == [1, 2] and got[1]["reward"] == 0.9
    png = plot_rewards(log, tmp_path / "plot.png")
    assert Path(png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_cli_errors_are_one_line_without_traceback(tmp_path, rows, capsys):
    from graphthink.cli import main

    data = tmp_path / "rows.jsonl"
    data.write_text("".join(json.dumps(r) + "\n" for r in rows["train"][:3]))
    bad = tmp_path / "bad.yaml"
    bad.write_text("grpo: {max_steps: 1}\nunknown_key: 3\n")
    base = ["train", "--dataset", str(data), "--output"]
    assert main([*base, str(tmp_path / "out"), "--config", str(bad)]) == 1
    err = capsys.readouterr().err
    assert "unknown_key" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    (tmp_path / "taken").mkdir()
    (tmp_path / "taken" / "x").write_text("")
    smoke = str(ROOT / "configs" / "cpu_smoke.yaml")
    assert main([*base, str(tmp_path / "taken"), "--config", smoke]) == 1
    assert "--resume" in capsys.readouterr().err
    assert main([*base, str(tmp_path / "new"), "--config", smoke, "--ablation", "no_everything"]) == 1
    assert "unknown ablation" in capsys.readouterr().err and not (tmp_path / "new").exists()
    assert main([*base, str(tmp_path / "new"), "--config", smoke, "--domain", str(tmp_path / "nope.gt")]) == 1
    assert "domain not found" in capsys.readouterr().err and not (tmp_path / "new").exists()


def test_stop_file_ends_training_after_the_current_step(tmp_path):
    from transformers import TrainerControl

    from graphthink.training.metrics import StopFile

    cb = StopFile(tmp_path / "STOP")
    assert not cb.on_step_end(None, None, TrainerControl()).should_training_stop
    (tmp_path / "STOP").touch()
    control = cb.on_step_end(None, None, TrainerControl())
    assert control.should_training_stop and control.should_save


def test_assistant_prefix_makes_a_templated_text_prompt(domain, rows):
    from transformers import AutoTokenizer

    from graphthink.models import resolve_model_dir

    tok = AutoTokenizer.from_pretrained(resolve_model_dir())
    ds = grpo_dataset(domain, rows["train"], max_rows=2, tokenizer=tok, assistant_prefix="<think>")
    prompt = ds[0]["prompt"]
    assert isinstance(prompt, str) and prompt.endswith("<|im_start|>assistant\n<think>")
    assert "Task graph" in prompt
