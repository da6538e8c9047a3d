"""`gtc fmt`: idempotent, keeps every comment and token, same IR before and after, atomic writes."""

from __future__ import annotations

import re
import shutil
import tempfile
from pathlib import Path

import pytest
from gt_strategies import comments, domain_tokens, layouts, render, token_values
from hypothesis import HealthCheck, given, settings

from compiler import check_file
from compiler.cli import main
from compiler.fmt import FormatError, format_text
from compiler.syntax import parse_text

REPO = Path(__file__).resolve().parents[2]
DOMAINS = REPO / "domains"
BAD = REPO / "tests" / "fixtures" / "bad"
GOOD = sorted(DOMAINS.glob("*.gt")) + sorted((REPO / "examples").rglob("*.gt"))
BAD_PARSING = [p for p in sorted(BAD.glob("*.gt")) if parse_text(p.read_text(encoding="utf-8"), p.name)[0]]


def ir_without_sources(path: Path) -> dict:
    domain, diags, _ = check_file(path)
    assert domain is not None, [d.message for d in diags if d.is_error]
    dump = domain.model_dump()
    dump.pop("sources")
    return dump


def check_formatting(text: str) -> str:
    out = format_text(text)
    assert format_text(out) == out, "not idempotent"
    assert comments(out) == comments(text), "comments lost or reordered"
    assert token_values(out) == token_values(text), "tokens changed"
    assert all(len(line) <= 120 or '"' in line or "//" in line or "#" in line for line in out.splitlines())
    return out


@pytest.mark.parametrize("path", GOOD + BAD_PARSING, ids=[p.name for p in GOOD + BAD_PARSING])
def test_idempotent_and_keeps_comments(path: Path):
    check_formatting(path.read_text(encoding="utf-8"))


@pytest.mark.parametrize("path", GOOD, ids=[p.name for p in GOOD])
def test_same_ir_after_formatting(path: Path, tmp_path: Path):
    for folder in ("domains", "examples"):  # keep relative includes (examples extend domains) working
        shutil.copytree(REPO / folder, tmp_path / folder)
    copy = tmp_path / path.relative_to(REPO)
    before = ir_without_sources(copy)
    copy.write_text(format_text(path.read_text(encoding="utf-8")), encoding="utf-8")
    assert ir_without_sources(copy) == before


@pytest.mark.parametrize("path", BAD_PARSING[:12], ids=[p.name for p in BAD_PARSING[:12]])
def test_same_diagnostics_after_formatting(path: Path, tmp_path: Path):
    work = tmp_path / "bad"
    shutil.copytree(BAD, work)
    codes = sorted(d.code for d in check_file(work / path.name)[1])
    (work / path.name).write_text(format_text(path.read_text(encoding="utf-8")), encoding="utf-8")
    assert sorted(d.code for d in check_file(work / path.name)[1]) == codes


MESSY = """# header
domain   messy "Messy \\"quoted\\" domain"   // on domain
metaclass obj = Apple,Knife ,   Bread # members
predicate holding( x )"holds {x}"
predicate hand_empty
// before the subtask
subtask Pick( o:obj ) "pick {the o}" {   // on header
  // inside, before pre
  pre hand_empty // on pre
  pre
     holding(o),   // first of two
     not hand_empty  // second of two
  post holding(o)

  // before the closing brace
}   // after it
subtask Put(o: obj) "put" { pre holding(o) post hand_empty, not holding(o) }


// at the end
"""

MESSY_FORMATTED = """# header
domain messy "Messy \\"quoted\\" domain"  // on domain
metaclass obj = Apple, Knife, Bread  # members
predicate holding(x) "holds {x}"
predicate hand_empty

// before the subtask
subtask Pick(o: obj) "pick {the o}" {  // on header
  // inside, before pre
  pre  hand_empty  // on pre
  // first of two
  // second of two
  pre  holding(o), not hand_empty
  post holding(o)

  // before the closing brace
}  // after it

subtask Put(o: obj) "put" {
  pre  holding(o)
  post hand_empty, not holding(o)
}

// at the end
"""


def test_canonical_layout():
    assert check_formatting(MESSY) == MESSY_FORMATTED


def test_long_lists_wrap():
    members = ", ".join(f"Thing{i}" for i in range(40))
    says = " | ".join(f'"Put the {i} {{o}} somewhere sensible."' for i in range(6))
    text = f'domain d\nmetaclass obj "things" = {members}\ntask t(o: obj) {{\n  say {says}\n  goal has(o)\n}}\n'

    out = check_formatting(text)
    lines = out.splitlines()
    assert all(len(line) <= 120 for line in lines)
    cont = [line for line in lines if line.startswith("      | ")]
    assert cont, out  # say alternatives continue on lines starting with '|', aligned under the first
    align = " " * len('metaclass obj "things" = ')
    meta = [line for line in lines if line.startswith(align + "Thing")]
    assert len(meta) >= 2  # members continue aligned under the first one


def test_language_doc_example_compiles_and_is_canonical(tmp_path: Path):
    doc = (REPO / "docs" / "language.md").read_text(encoding="utf-8")
    example = doc.split("```\n")[1]
    path = tmp_path / "tea.gt"
    path.write_text(example, encoding="utf-8")
    domain, diags, _ = check_file(path)
    assert domain is not None and diags == []
    assert ("Pick", "Put") in domain.edge_set and ("Pick", "Pick") not in domain.edge_set
    assert format_text(example) == example


def test_syntax_error_is_reported_not_formatted():
    with pytest.raises(FormatError, match=r"f\.gt:2:\d+: error\[E00"):
        format_text('domain d\npredicate p(x "open\n', "f.gt")


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(domain_tokens(), layouts)
def test_round_trip_on_generated_domains(tokens, seps):
    text = render(tokens, seps)
    out = check_formatting(text)
    if not comments(text) and "\n\n" not in text:  # blank lines and comments are kept; the rest is canonical
        assert out == format_text(render(tokens))
    with tempfile.TemporaryDirectory() as tmp:
        a, b = Path(tmp) / "a.gt", Path(tmp) / "b.gt"
        a.write_text(text, encoding="utf-8")
        b.write_text(out, encoding="utf-8")
        assert ir_without_sources(a) == ir_without_sources(b)


# ---- the command ---------------------------------------------------------------------------------
def test_fmt_command_check_then_write(tmp_path: Path, capsys):
    path = tmp_path / "messy.gt"
    path.write_text(MESSY, encoding="utf-8")
    assert main(["fmt", "--check", str(path)]) == 1
    assert "would reformat" in capsys.readouterr().err
    assert path.read_text(encoding="utf-8") == MESSY
    assert main(["fmt", str(tmp_path)]) == 0  # a directory: every .gt below it
    assert path.read_text(encoding="utf-8") == MESSY_FORMATTED
    assert main(["fmt", "--check", str(path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["messy.gt"]  # no temp files left


def test_fmt_command_bad_input(tmp_path: Path, capsys):
    broken = tmp_path / "broken.gt"
    broken.write_text('domain d\npredicate p(x "open\n', encoding="utf-8")
    binary = tmp_path / "binary.gt"
    binary.write_bytes(b"domain \x00")
    assert main(["fmt", str(broken)]) == 1
    err = capsys.readouterr().err
    assert "error[E002]" in err and re.search(r"^\s+\| *\^", err, re.MULTILINE) and "Traceback" not in err
    assert broken.read_text(encoding="utf-8") == 'domain d\npredicate p(x "open\n'
    assert main(["fmt", str(binary), str(tmp_path / "missing.gt")]) == 2
    assert capsys.readouterr().err.count("error[E801]") == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["binary.gt", "broken.gt"]


def test_fmt_keeps_file_mode(tmp_path: Path):
    path = tmp_path / "m.gt"
    path.write_text(MESSY, encoding="utf-8")
    path.chmod(0o640)
    assert main(["fmt", str(path)]) == 0
    assert path.stat().st_mode & 0o777 == 0o640
