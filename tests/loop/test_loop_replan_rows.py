"""Training rows for the LLM replanner: the rule replanner's decisions in closed-loop episodes, in the
replanner's own prompt and answer contract, trained as the replanner is asked."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import pytest

from graphthink.cli import main
from graphthink.datasets.rows import Row, write_rows
from graphthink.loop import ablation, run_episode
from graphthink.memory.vocab import Vocabulary
from graphthink.planner.backends import ScriptedBackend
from graphthink.replanning.backends import ReplanGenerator
from graphthink.replanning.decision import parse_verdict
from graphthink.replanning.distill import replan_rows
from graphthink.replanning.episodes import from_row
from graphthink.replanning.replanner import Replanner
from graphthink.training.data import load_rows
from graphthink.training.sft import sft_records

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def train_rows(alfred_rows):
    return [Row.model_validate(r) for r in alfred_rows["train"]]


@pytest.fixture(scope="module")
def rows(alfred_domain, train_rows):
    stats: Counter[str] = Counter()
    out = list(replan_rows(alfred_domain, train_rows, stats=stats))
    return out, stats


def test_rows_teach_both_verdicts_in_the_contract(rows, train_rows):
    out, stats = rows
    verdicts = [parse_verdict(r.answer) for r in out]
    assert {v.verdict for v in verdicts} == {"keep", "revise"}
    assert all(v.steps for v in verdicts if v.verdict == "revise")
    assert all(r.prompt.startswith("Goal: ") and "Scene graph:" in r.prompt for r in out)
    assert stats["episodes"] == len(train_rows)
    assert stats["keep"] <= max(stats["revise"], 1) * len(train_rows)  # capped per episode
    assert len({r.id for r in out}) == len(out)


def test_a_revision_row_is_what_the_llm_path_takes(alfred_domain, rows, train_rows):
    """The rules' revision, written in the contract and given back as the model's answer to the same prompt,
    passes the LLM path's verifier and is taken as the model's own."""
    out, _ = rows
    first = next(r for r in out if r.answer.startswith("REVISE"))
    row = next(r for r in train_rows if r.id == first.task)
    answers = {first.prompt: first.answer}
    backend = ScriptedBackend(lambda messages: answers.get(messages[-1]["content"], "KEEP"))
    replanner = Replanner(alfred_domain, ReplanGenerator(backend))
    run_episode(alfred_domain, Vocabulary(alfred_domain), from_row(row), replanner, ablation("full"))
    taken = [d for d in replanner.log if d.prompt == first.prompt]
    assert taken and taken[0].source == "scripted" and taken[0].verdict == "revise"
    assert [s.text() for s in taken[0].plan] == [s.text() for s in parse_verdict(first.answer).steps]


def test_sft_sends_a_replanner_row_as_the_replanner_does(rows):
    row = rows[0][0].model_dump()
    record = sft_records(None, [row], "compact")[0]
    backend = ScriptedBackend(["KEEP"])
    ReplanGenerator(backend).generate(row["prompt"])
    assert record["prompt"] == backend.prompts[0]
    assert record["completion"] == [{"role": "assistant", "content": row["answer"]}]


def test_cli_writes_rows_training_reads(tmp_path, train_rows, capsys):
    src, out = tmp_path / "train.jsonl", tmp_path / "replan.jsonl"
    write_rows(src, train_rows[:8])
    assert main(["dataset", "replan", "--from", str(src), "--out", str(out), "--quiet"]) == 0
    assert "replanner rows" in capsys.readouterr().out
    loaded = load_rows(out)
    assert loaded and all(r["kind"] == "replan" for r in loaded)


@pytest.mark.parametrize("argv, message", [
    (["dataset", "replan", "--out", "{out}"], "replan needs --from ROWS"),
    (["dataset", "replan", "--from", "{missing}", "--out", "{out}"], "no such file"),
    (["dataset", "replan", "--from", "{src}", "--out", "{src}"], "would replace the input"),
    (["dataset", "replan", "--from", "{src}", "--out", "{out}", "--noise", "2,0"], "lie in [0, 1]"),
    (["dataset", "replan", "--from", "{src}", "--out", "{out}", "--keep-per-revise", "inf"], "a finite number"),
    (["dataset", "replan", "--from", "{src}", "--out", "{out}", "--split", "train"], "--split does not apply"),
    (["dataset", "alfred", "--from", "{src}", "--out", "{out}"], "--from does not apply"),
])
def test_cli_bad_input_is_one_line_and_writes_nothing(tmp_path, train_rows, capsys, argv, message):
    src, out = tmp_path / "train.jsonl", tmp_path / "replan.jsonl"
    write_rows(src, train_rows[:2])
    names = {"out": str(out), "src": str(src), "missing": str(tmp_path / "nope.jsonl")}
    assert main([a.format(**names) for a in argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_cli_refuses_rows_the_alfred_world_cannot_run(tmp_path, capsys):
    src, out = tmp_path / "vh.jsonl", tmp_path / "replan.jsonl"
    row = {"id": "vh-0", "domain": "domains/virtualhome.gt", "task_type": "watch_tv", "floor_plan": "TrimmedTestScene1",
           "seed": 0, "instruction": "Watch TV.", "env_objects": {"obj": ["television"]}, "gt_plan": [],
           "critical": [], "goal": [], "horizon": 0, "task_args": {}}
    src.write_text(json.dumps(row) + "\n", encoding="utf-8")
    assert main(["dataset", "replan", "--from", str(src), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "no 'translate alfred' block" in err and "Traceback" not in err and not out.exists()


def test_training_data_checks_replanner_rows(tmp_path):
    path = tmp_path / "bad.jsonl"
    path.write_text(json.dumps({"kind": "replan", "prompt": "Goal: x"}) + "\n", encoding="utf-8")
    with pytest.raises(ValueError, match=r"bad.jsonl:1:1: replanner row lacks a text answer"):
        load_rows(path)


def test_grpo_refuses_replanner_rows(tmp_path, rows, capsys):
    data = tmp_path / "replan.jsonl"
    data.write_text("".join(r.model_dump_json() + "\n" for r in rows[0][:4]), encoding="utf-8")
    output = tmp_path / "run"
    rc = main(["train", "--stage", "grpo", "--config", str(ROOT / "configs/cpu_smoke.yaml"), "--dataset", str(data),
               "--output", str(output)])
    assert rc != 0 and "train with --stage sft" in capsys.readouterr().err
    assert not output.exists()
