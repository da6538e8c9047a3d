"""Diagnostics: severities from the code table, related spans, the API's error level and gtc check --Werror."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from compiler import CompileError, CompileWarning, Severity, check_file, compile_file
from compiler.ast import Span
from compiler.diagnostics import CODES, SEVERITY, Diagnostic, render_json, render_text
from graphthink.domain import load_domain

ROOT = Path(__file__).resolve().parents[2]
BAD = ROOT / "tests" / "fixtures" / "bad"
WARNS = BAD / "W701_unreachable.gt"


def test_a_diagnostic_takes_its_severity_from_the_code_table():
    assert set(SEVERITY) == set(CODES)
    assert {c for c, s in SEVERITY.items() if s is Severity.WARNING} == {c for c in CODES if c.startswith("W")}
    warning = Diagnostic("W701", "unreachable", Span("x.gt", 1, 1))
    assert warning.severity is Severity.WARNING and not warning.is_error
    assert Diagnostic("E105", "duplicate", Span("x.gt", 1, 1)).is_error
    with pytest.raises(ValueError, match="unknown diagnostic code 'E999'"):
        Diagnostic("E999", "no such code", Span("x.gt", 1, 1))


@pytest.mark.parametrize("fixture", ["E105_duplicate_subtask.gt", "E105_duplicate_member.gt"])
def test_a_duplicate_points_at_the_first_declaration(fixture):
    _, diags, texts = check_file(BAD / fixture)
    (dup,) = [d for d in diags if d.code == "E105"]
    (first,) = dup.related
    assert first.message.startswith("first ") and first.span.file == dup.span.file
    assert (first.span.line, first.span.column) < (dup.span.line, dup.span.column)
    assert render_text(dup, texts).splitlines()[-1] == (
        f"  note:     {first.span.file}:{first.span.line}:{first.span.column}: {first.message}")
    (row,) = [r for r in json.loads(render_json(diags)) if r["code"] == "E105"]
    assert row["related"] == [{"message": first.message, "file": first.span.file, "line": first.span.line,
                               "column": first.span.column}]


def test_warnings_are_issued_below_the_error_level_and_raise_at_it():
    with pytest.warns(CompileWarning, match=r"warning\[W701\]"):
        assert compile_file(WARNS).name == "tiny"
    with pytest.raises(CompileError, match=r"1 error\(s\) or warning\(s\); first:\n.*warning\[W701\]"):
        compile_file(WARNS, level=Severity.WARNING)
    with pytest.raises(CompileError, match=r"warning\[W701\]"):
        load_domain(WARNS, level=Severity.WARNING)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        compile_file(ROOT / "domains" / "alfred.gt", level=Severity.WARNING)  # no warning: nothing is issued


def test_gtc_check_werror_fails_on_warnings():
    def gtc(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "compiler.cli", "check", *args], cwd=ROOT, capture_output=True,
                              text=True, timeout=120)

    plain, strict = gtc(str(WARNS)), gtc("--Werror", str(WARNS))
    assert plain.returncode == 0 and "ok:" in plain.stderr
    assert strict.returncode == 1 and "warning[W701]" in strict.stderr and "ok:" not in strict.stderr
    assert gtc("--Werror", "domains/alfred.gt").returncode == 0


def test_the_graphthink_cli_prints_a_domains_warnings_as_gtc_does():
    rel = WARNS.relative_to(ROOT)
    code = ("from graphthink.cli import _show_compile_warnings; from graphthink.domain import load_domain; "
            f"_show_compile_warnings(); load_domain({str(rel)!r})")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stderr.startswith(f"{rel}:19:9: warning[W701]: subtask 'Lift'"), out.stderr
    assert "CompileWarning" not in out.stderr
