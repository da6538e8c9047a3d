"""The evaluate modules' --out: a file they did not write is refused before any work and left as it was; one of
their own reports may be replaced (compiler.atomic.check_file_replaceable)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from compiler.atomic import OutputRefused, check_file_replaceable, json_object_with
from graphthink.planner import evaluate as planner_evaluate
from graphthink.training import evaluate as training_evaluate


@pytest.mark.parametrize("main, prog", [(planner_evaluate.main, "planner.evaluate"),
                                        (training_evaluate.main, "evaluate")])
def test_a_users_file_at_out_is_refused_and_kept(main, prog, tmp_path: Path, capsys):
    out = tmp_path / "notes.json"
    out.write_text('{"mine": true}\n', encoding="utf-8")
    code = main(["--dataset", f"x={tmp_path / 'rows.jsonl'}" if prog == "planner.evaluate"
                 else str(tmp_path / "rows.jsonl"), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 1
    assert err.startswith(f"{prog}: error: {out}: exists and is not") and "refusing to replace it" in err
    assert out.read_text(encoding="utf-8") == '{"mine": true}\n'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.json"]


def test_only_an_own_report_or_nothing_is_replaceable(tmp_path: Path):
    ours = tmp_path / "report.json"
    ours.write_text(json.dumps({"summary": {}, "records": []}), encoding="utf-8")
    owned = lambda p: json_object_with(p, ("summary", "records"))  # noqa: E731
    check_file_replaceable(ours, owned, "a report")  # an earlier report: may be replaced
    check_file_replaceable(tmp_path / "new.json", owned, "a report")  # absent: fine
    for name, text in (("list.json", "[1, 2]"), ("other.json", '{"summary": 1}'), ("bad.json", "{"),
                       ("bytes.json", None)):
        path = tmp_path / name
        path.write_bytes(b"\xff\xfe") if text is None else path.write_text(text, encoding="utf-8")
        with pytest.raises(OutputRefused, match="refusing to replace it"):
            check_file_replaceable(path, owned, "a report")
    with pytest.raises(OutputRefused):
        check_file_replaceable(tmp_path, owned, "a report")  # a directory
    assert not json_object_with(ours, ("summary",), limit=4)  # too large to be read as a report
