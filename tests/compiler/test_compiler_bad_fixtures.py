"""Every malformed domain in tests/fixtures/bad/ gets its diagnostic at the stated line:col, no traceback."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from compiler.cli import main

REPO = Path(__file__).resolve().parents[2]
BAD = REPO / "tests" / "fixtures" / "bad"
CASES = sorted(BAD.glob("*.gt"))
EXPECT = re.compile(r"^// expect: (.+)$")
ITEM = re.compile(r"^(?P<code>[EW]\d{3}) (?:(?P<file>[\w./-]+\.gt):)?(?P<line>\d+):(?P<col>\d+)$")
CARET = re.compile(r"^\s+\| *\^+$", re.MULTILINE)


@dataclass(frozen=True)
class Expected:
    code: str
    file: str
    line: int
    column: int

    def head(self) -> str:
        severity = "warning" if self.code.startswith("W") else "error"
        return f"{self.file}:{self.line}:{self.column}: {severity}[{self.code}]"


def expectations(path: Path) -> list[Expected]:
    m = EXPECT.match(path.read_text(encoding="utf-8").splitlines()[0])
    assert m, f"{path.name}: first line must be '// expect: CODE line:col[, ...]'"
    out = []
    for item in m.group(1).split(", "):
        im = ITEM.match(item.strip())
        assert im, f"{path.name}: cannot read expectation {item!r}"
        out.append(Expected(im["code"], im["file"] or path.name, int(im["line"]), int(im["col"])))
    return out


def run_check(capsys, *args: str) -> tuple[int, str, str]:
    code = main(["check", *args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_enough_cases_covering_every_code():
    from compiler.diagnostics import CODES

    assert len(CASES) >= 40
    covered = {e.code for path in CASES for e in expectations(path)}
    # E801 (unusable input) is generated in tmp_path below; every other code has a fixture.
    assert set(CODES) - {"E801"} <= covered, sorted(set(CODES) - covered)


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_bad_fixture(path: Path, capsys, monkeypatch):
    monkeypatch.chdir(BAD)
    expected = expectations(path)
    code, out, err = run_check(capsys, path.name)
    text = out + err
    assert "Traceback" not in text
    for e in expected:
        assert e.head() in text, f"{e.head()} not in:\n{text}"
    assert code == (1 if any(e.code.startswith("E") for e in expected) else 0)
    assert CARET.search(err), "no caret line under the source"

    code_json, out_json, _ = run_check(capsys, "--format", "json", path.name)
    assert code_json == code
    rows = json.loads(out_json)
    for row in rows:
        assert {"file", "line", "column", "code", "message", "severity"} <= set(row)
    got = {(r["code"], r["file"], r["line"], r["column"]) for r in rows}
    for e in expected:
        assert (e.code, e.file, e.line, e.column) in got


def test_several_syntax_errors_are_all_reported(capsys, monkeypatch):
    monkeypatch.chdir(BAD)
    _, _, err = run_check(capsys, "syntax_several_errors.gt")
    assert err.count("error[E00") == 3
    assert "3 error(s)" in err


@pytest.mark.parametrize("name, hint", [
    ("E101_undefined_metaclass.gt", "did you mean 'rec'?"),
    ("E102_undefined_predicate.gt", "did you mean 'holding'?"),
    ("E103_undefined_subtask_in_allow.gt", "did you mean 'Put'?"),
    ("E104_undefined_constant.gt", "did you mean 'Table'?"),
    ("E203_bad_default_typo.gt", "did you mean 'Fridge'?"),
    ("E301_unknown_target.gt", "did you mean 'sim'?"),
    ("E302_unknown_action.gt", "did you mean 'Grab'?"),
    ("E403_task_placeholder.gt", "did you mean 'r'?"),
    ("E503_data_key_missing.gt", "did you mean 'pickupable'?"),
    ("syntax_uppercase_keyword.gt", "keywords are lower case: 'subtask'"),
])
def test_help_lines(name: str, hint: str, capsys, monkeypatch):
    monkeypatch.chdir(BAD)
    _, _, err = run_check(capsys, name)
    assert f"help:     {hint}" in err


def test_expected_and_found_are_printed(capsys, monkeypatch):
    monkeypatch.chdir(BAD)
    _, _, err = run_check(capsys, "syntax_missing_comma.gt")
    assert "expected: " in err and "found:    'not'" in err


def test_data_file_failure_does_not_cascade(capsys, monkeypatch):
    monkeypatch.chdir(BAD)
    for name in ("E503_data_file_missing.gt", "E504_data_not_names.gt"):
        _, _, err = run_check(capsys, name)
        assert "1 error(s)" in err, err


def _unusable_inputs(tmp_path: Path) -> dict[str, Path]:
    binary = tmp_path / "binary.gt"
    binary.write_bytes(b'domain x "\x00\x01\x02"\n')
    latin = tmp_path / "latin1.gt"
    latin.write_bytes('domain café "crème brûlée"\n'.encode("latin-1"))
    return {"binary": binary, "latin-1": latin, "missing": tmp_path / "nothere.gt", "directory": tmp_path}


@pytest.mark.parametrize("kind", ["binary", "latin-1", "missing", "directory"])
def test_unusable_input_exits_2(kind: str, tmp_path: Path, capsys):
    path = _unusable_inputs(tmp_path)[kind]
    code, out, err = run_check(capsys, str(path))
    assert code == 2
    assert "Traceback" not in out + err
    assert "error[E801]" in err
    code, out, _ = run_check(capsys, "--format", "json", str(path))
    assert code == 2 and json.loads(out)[0]["code"] == "E801"


def test_latin1_names_the_bad_byte(tmp_path: Path, capsys):
    _, _, err = run_check(capsys, str(_unusable_inputs(tmp_path)["latin-1"]))
    assert "0xe9 at line 1, column 11" in err


def _gtc(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "compiler.cli", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=120, env={"PYTHONPATH": str(REPO), "PATH": ""})


def test_exit_codes_via_subprocess(tmp_path: Path):
    bad = _gtc("check", "E102_undefined_predicate.gt", "W703_missing_translation.gt", cwd=BAD)
    assert bad.returncode == 1
    assert "E102_undefined_predicate.gt:16:8: error[E102]" in bad.stderr
    assert "warning[W703]" in bad.stderr and "Traceback" not in bad.stderr
    warn_only = _gtc("check", "W703_missing_translation.gt", cwd=BAD)
    assert warn_only.returncode == 0
    unusable = _gtc("check", str(_unusable_inputs(tmp_path)["binary"]), cwd=BAD)
    assert unusable.returncode == 2 and "Traceback" not in unusable.stderr
    good = _gtc("check", str(REPO / "domains" / "alfred.gt"), cwd=REPO)
    assert good.returncode == 0, good.stderr
