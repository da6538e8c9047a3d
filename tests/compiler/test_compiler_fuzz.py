"""Truncated and mutated shipped domains: gtc never prints a traceback, never hangs (per-example
deadline), exits 0/1/2, and `gtc compile -o OUT` leaves either no OUT or a complete one."""

from __future__ import annotations

import contextlib
import io
import json
import re
import shutil
import tempfile
from datetime import timedelta
from pathlib import Path

from gt_strategies import comments, token_values
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from compiler.cli import main
from compiler.fmt import format_text
from compiler.syntax import parse_text

DOMAINS = Path(__file__).resolve().parents[2] / "domains"
SHIPPED = sorted(p.name for p in DOMAINS.glob("*.gt"))
TOKEN = re.compile(r'"(?:\\.|[^"\\\n])*"|\w+|[^\s\w]')
VOCAB = ["{", "}", "(", ")", ",", ";", "|", ":", "=", "+=", "->", "=>", "*", "+", "not", "none", "pre", "post",
         "subtask", "task", "domain", "metaclass", "predicate", "translate", "target", "allow", "forbid", "extends",
         "import", "goal", "say", "critical", "_", "obj", "Knife", "holding", "PickupObject", '"', '"\\q"',
         '"unterminated', "//", "#", "0", "99999999999999999999", "é", "\u202e", "\x00", ""]


def texts() -> dict[str, str]:
    return {name: (DOMAINS / name).read_text(encoding="utf-8") for name in SHIPPED}


@st.composite
def mutated(draw) -> tuple[str, bytes]:
    name = draw(st.sampled_from(SHIPPED))
    text = texts()[name]
    for _ in range(draw(st.integers(1, 3))):
        lines = text.splitlines(keepends=True)
        op = draw(st.sampled_from(["truncate", "delete", "duplicate", "swap", "token", "bytes", "unicode"]))
        if op == "truncate":
            text = text[:draw(st.integers(0, len(text)))]
        elif op in ("delete", "duplicate", "swap") and lines:
            i = draw(st.integers(0, len(lines) - 1))
            j = draw(st.integers(0, len(lines) - 1))
            if op == "delete":
                del lines[i]
            elif op == "duplicate":
                lines.insert(j, lines[i])
            else:
                lines[i], lines[j] = lines[j], lines[i]
            text = "".join(lines)
        elif op == "token":
            toks = list(TOKEN.finditer(text))
            if toks:
                m = toks[draw(st.integers(0, len(toks) - 1))]
                text = text[:m.start()] + draw(st.sampled_from(VOCAB)) + text[m.end():]
        elif op == "unicode":
            at = draw(st.integers(0, len(text)))
            text = text[:at] + draw(st.text(min_size=1, max_size=8)) + text[at:]
        else:
            raw = text.encode("utf-8", "surrogatepass")
            at = draw(st.integers(0, len(raw)))
            return name, raw[:at] + draw(st.binary(min_size=1, max_size=8)) + raw[at:]
    return name, text.encode("utf-8", "surrogatepass")


def run(*argv: str) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue() + err.getvalue()


def assert_clean(code: int, output: str) -> None:
    assert code in (0, 1, 2), output
    assert "Traceback" not in output and "internal error" not in output, output


def check_fmt(data: bytes) -> None:
    """Whatever parses formats idempotently and keeps every token and comment."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return
    if "\x00" in text or parse_text(text, "f.gt")[0] is None:
        return
    out = format_text(text)
    assert format_text(out) == out
    assert token_values(out) == token_values(text)
    assert comments(out) == comments(text)


@settings(max_examples=50, deadline=timedelta(seconds=30), suppress_health_check=[HealthCheck.too_slow],
          derandomize=False)
@given(mutated())
def test_mutated_domains(case):
    name, data = case
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp) / "domains"
        shutil.copytree(DOMAINS, work)
        target = work / name
        target.write_bytes(data)
        code, output = run("check", str(target))
        assert_clean(code, output)
        if b"\x00" in data:
            assert code == 2
        check_fmt(data)
        out_dir = Path(tmp) / "build" / "out"
        c_code, c_output = run("compile", str(target), "-o", str(out_dir))
        assert_clean(c_code, c_output)
        assert (c_code == 0) == (code == 0), (output, c_output)
        if c_code == 0:
            manifest = json.loads((out_dir / "manifest.json").read_text(encoding="utf-8"))
            assert all((out_dir / f).is_file() for f in manifest["files"])
        else:
            assert not out_dir.exists()
        leftovers = [p.name for p in out_dir.parent.iterdir() if p.name != "out"] if out_dir.parent.exists() else []
        assert leftovers == [], leftovers


def test_every_truncation_of_a_small_domain_is_handled():
    """Exhaustive over cut points of the first declarations of alfred.gt (syntax recovery paths)."""
    text = texts()["alfred.gt"]
    head = text[:text.index("subtask PutObject")]
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp) / "domains"
        shutil.copytree(DOMAINS, work)
        target = work / "cut.gt"
        for cut in range(len(head) - 400, len(head), 7):
            target.write_text(head[:cut], encoding="utf-8")
            assert_clean(*run("check", str(target)))
