"""scripts/select_rows.py keeps the rows that use a subtask within a horizon, and refuses an empty selection."""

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
    assert "no row uses 'Heat'" in err and "HeatObject" in err
    assert not out.exists()


def test_an_output_over_the_input_or_onto_a_directory_is_refused(select_rows, alfred_rows, tmp_path, capsys):
    src = tmp_path / "rows.jsonl"
    original = "".join(json.dumps(r) + "\n" for r in alfred_rows["train"])
    src.write_text(original)
    assert select_rows([str(src), str(src), "--with-subtask", "HeatObject"]) == 2
    assert "would replace the input" in capsys.readouterr().err and src.read_text() == original
    assert select_rows([str(src), str(tmp_path), "--with-subtask", "HeatObject"]) == 2
    assert "is a directory" in capsys.readouterr().err
