"""scripts/select_rows.py keeps the rows that pass its filters (subtask, horizon, step counts, instruction, other
datasets), samples them, and refuses an empty selection."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "select_rows.py"


@pytest.fixture(scope="module")
def select_rows():
    spec = importlib.util.spec_from_file_location("select_rows", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.main


def test_keeps_rows_with_the_subtask_and_at_most_the_horizon(select_rows, alfred_rows, tmp_path):
    rows = alfred_rows["train"]
    src = tmp_path / "rows.jsonl"
    src.write_text("".join(json.dumps(r) + "\n" for r in rows))
    out = tmp_path / "out.jsonl"
    assert select_rows([str(src), str(out), "--with-subtask", "HeatObject", "--max-horizon", "4"]) == 0
    kept = [json.loads(line) for line in out.read_text().splitlines()]
    expected = [r["id"] for r in rows if any(s.startswith("HeatObject(") for s in r["gt_plan"]) and r["horizon"] <= 4]
    assert expected and [r["id"] for r in kept] == expected


def test_no_matching_row_is_an_error_and_writes_nothing(select_rows, alfred_rows, tmp_path, capsys):
    src = tmp_path / "rows.jsonl"
    src.write_text("".join(json.dumps(r) + "\n" for r in alfred_rows["train"]))
    out = tmp_path / "out.jsonl"
    assert select_rows([str(src), str(out), "--with-subtask", "Heat"]) == 2
    err = capsys.readouterr().err
    assert "no row passes the filters" in err and "HeatObject" in err
    assert not out.exists()


def test_an_output_over_the_input_or_onto_a_directory_is_refused(select_rows, alfred_rows, tmp_path, capsys):
    src = tmp_path / "rows.jsonl"
    original = "".join(json.dumps(r) + "\n" for r in alfred_rows["train"])
    src.write_text(original)
    assert select_rows([str(src), str(src), "--with-subtask", "HeatObject"]) == 2
    assert "would replace the input" in capsys.readouterr().err and src.read_text() == original
    assert select_rows([str(src), str(tmp_path), "--with-subtask", "HeatObject"]) == 2
    assert "is a directory" in capsys.readouterr().err
    other = tmp_path / "other.jsonl"
    other.write_text(original)
    assert select_rows([str(src), str(other), "--exclude", str(other)]) == 2
    assert "would replace the input" in capsys.readouterr().err and other.read_text() == original


def test_step_counts_instruction_exclusion_and_sampling(select_rows, alfred_rows, tmp_path):
    rows = alfred_rows["train"]
    first, second = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    first.write_text("".join(json.dumps(r) + "\n" for r in rows[: len(rows) // 2]))
    second.write_text("".join(json.dumps(r) + "\n" for r in rows[len(rows) // 2 :]))

    def pickups(r):
        return sum(s.startswith("PickupObject(") and s.endswith("Knife)") for s in r["gt_plan"])

    out = tmp_path / "knife.jsonl"
    assert select_rows([str(first), str(second), str(out), "--min-uses", "PickupObject(*Knife)=1",
                        "--max-uses", "SliceObject=1"]) == 0
    kept = [json.loads(line)["id"] for line in out.read_text().splitlines()]
    slices = {r["id"]: sum(s.startswith("SliceObject(") for s in r["gt_plan"]) for r in rows}
    expected = [r["id"] for r in rows if pickups(r) >= 1 and slices[r["id"]] <= 1]
    assert expected and kept == expected
    # the instruction filter ignores case; --every then --head sample what passed, in order
    word = rows[0]["instruction"].split()[1]
    sampled = tmp_path / "sampled.jsonl"
    assert select_rows([str(first), str(second), str(sampled), "--instruction-contains", word.upper(),
                        "--every", "2", "--head", "3"]) == 0
    passed = [r["id"] for r in rows if word.lower() in r["instruction"].lower()]
    assert [json.loads(line)["id"] for line in sampled.read_text().splitlines()] == passed[::2][:3]
    # --exclude drops the rows whose instruction another dataset has
    rest = tmp_path / "rest.jsonl"
    assert select_rows([str(first), str(second), str(rest), "--exclude", str(out)]) == 0
    dropped = {json.loads(line)["instruction"] for line in out.read_text().splitlines()}
    assert [json.loads(line)["id"] for line in rest.read_text().splitlines()] == [
        r["id"] for r in rows if r["instruction"] not in dropped]


def test_a_malformed_bound_is_a_usage_error(select_rows, alfred_rows, tmp_path, capsys):
    src = tmp_path / "rows.jsonl"
    src.write_text("".join(json.dumps(r) + "\n" for r in alfred_rows["train"]))
    with pytest.raises(SystemExit) as exit_info:
        select_rows([str(src), str(tmp_path / "out.jsonl"), "--min-uses", "SliceObject"])
    assert exit_info.value.code == 2
    assert "expected PATTERN=N" in capsys.readouterr().err and not (tmp_path / "out.jsonl").exists()
