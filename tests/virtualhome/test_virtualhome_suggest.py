"""`gtc suggest`: skill parsing, the constrained interface grammar, repair, the compiler check, the edge diff."""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

import pytest

from compiler import compile_file
from compiler.cli import main as gtc
from compiler.suggest import (
    Proposal,
    SuggestError,
    check,
    edge_lines,
    interface_grammar,
    parse_skill,
    repair,
    suggest,
)

ROOT = Path(__file__).resolve().parents[2]
VH = ROOT / "domains" / "virtualhome.gt"


@pytest.fixture(scope="module")
def vh():
    return compile_file(VH)


def test_parameter_classes_come_from_the_translations(vh):
    skill = parse_skill(vh, "Load", "WALK(w); OPEN(w); PUTBACK(o, w)")
    assert dict(skill.params) == {"w": ("openable",), "o": ("grabbable",)}
    assert skill.target == "virtualhome"
    typed = parse_skill(vh, "Load(o: clothes, w: washer)", "WALK(w); PUTBACK(o, w)")
    assert typed.signature() == "Load(o: clothes, w: washer)"


@pytest.mark.parametrize("name, steps, message", [
    ("Load", "WALK(w); PUTBAK(o, w)", "did you mean 'PUTBACK'"),
    ("Load", "WALK(w, o)", "takes 1 argument"),
    ("Load", "WALK w", "must be written ACTION"),
    ("PickUp", "GRAB(o)", "already has a subtask"),
    ("Load(o: clothez)", "GRAB(o)", "did you mean 'clothes'"),
])
def test_bad_input_is_one_clear_error(vh, name, steps, message):
    with pytest.raises(SuggestError, match=message):
        parse_skill(vh, name, steps)


def test_grammar_admits_only_declared_predicates_over_skill_terms(vh):
    g = interface_grammar(vh, parse_skill(vh, "Load(o: clothes, w: washer)", "WALK(w); PUTBACK(o, w)"))
    assert '"on(" arg_on_0 ", " arg_on_1 ")"' in g and '"sitting"' in g and "flying" not in g
    assert re.search(r'^arg_is_on_0 ::= "w"$', g, re.M)  # only switchables are ever on: not the clothes
    assert re.search(r'^arg_on_0 ::= "o"$', g, re.M)  # only grabbables are put on things: not the machine


def test_repair_keeps_declared_literals_and_drops_contradictions(vh):
    skill = parse_skill(vh, "Load(o: clothes, w: washer)", "WALK(w); PUTBACK(o, w)")
    p = repair(vh, skill, "pre: holding(o), flying(o)\npost: on(o, w), not on(o, w), holding(x), not holding(o)\n")
    assert p.pre == ("holding(o)",) and p.post == ("on(o, w)", "not holding(o)")
    assert len(p.repairs) == 3


def test_checked_proposal_and_its_edges(vh):
    skill = parse_skill(vh, "Load(o: clothes, w: washer)", "WALK(w); PUTBACK(o, w)")
    good = Proposal(("holding(o)",), ("on(o, w)", "not holding(o)"), "")
    cand, problems = check(VH, skill, good)
    assert cand is not None and problems == []
    added = "\n".join(edge_lines(vh, cand, "Load"))
    assert "PickUp -> Load   (compatibility: established PickUp: holding(o))" in added
    assert "Load -> SwitchOn" in added and "Put -> Load" not in added
    assert check(VH, skill, Proposal(("holding(o)",), (), ""))[0] is None
    bad, why = check(VH, skill, Proposal((), ("holding(o)", "not holding(o)"), ""))
    assert bad is None and "contradictory effects" in why[0]


@pytest.mark.slow
def test_gtc_suggest_with_the_bundled_model(capsys):
    code = gtc(["suggest", str(VH), "Load(o: clothes, w: washer)", "WALK(w); OPEN(w); PUTBACK(o, w)"])
    out, err = capsys.readouterr()
    assert code in (0, 1)
    if code == 0:  # whatever is shown as a suggestion must compile
        assert "checked by the compiler" in out and "edges it would add" in out
        text = out.split("adding it to", 1)[1].split("\n", 1)[1].split("edges it would add")[0]
        body = "\n".join(ln for ln in text.splitlines() if not ln.startswith("//"))
        tmp = ROOT / "build" / "test_suggest_candidate.gt"
        tmp.parent.mkdir(exist_ok=True)
        tmp.write_text(f'domain cand "c"\nextends "{VH}"\n{body}', encoding="utf-8")
        try:
            assert compile_file(tmp).subtask_by_name["Load"]
        finally:
            tmp.unlink()
    else:
        assert "did not check; here is why" in err


@pytest.mark.parametrize("pre, post, message", [
    ((), ("inside(o, o)",), "post 'inside(o, o)' relates 'o' to itself"),
    (("on(w, w)",), ("holding(o)",), "pre 'on(w, w)' relates 'w' to itself"),
    (("holding(o)",), ("holding(o)", "on(o, w)"), "post 'holding(o)' is also a precondition"),
])
def test_degenerate_proposals_are_rejected_with_a_clear_message(vh, pre, post, message):
    skill = parse_skill(vh, "Load(o: clothes, w: washer)", "WALK(w); PUTBACK(o, w)")
    cand, problems = check(VH, skill, Proposal(pre, post, ""))
    assert cand is None and len(problems) == 1 and message in problems[0]
    assert problems[0].startswith("degenerate proposal: ") and "\n" not in problems[0]


def test_suggest_decodes_through_a_backend_and_retries_after_a_degenerate_proposal(vh, capsys):
    """The loop hands each prompt and the interface grammar to the backend (the planner's, here scripted); a
    degenerate first answer is fed back, the second is checked and printed with its edges."""
    from graphthink.planner.backends import ScriptedBackend

    backend = ScriptedBackend(["pre: none\npost: on(o, o)\n", "pre: holding(o)\npost: on(o, w), not holding(o)\n"])
    args = argparse.Namespace(file=str(VH), name="Load(o: clothes, w: washer)", steps="WALK(w); PUTBACK(o, w)",
                              model=None)
    assert suggest(args, backend) == 0
    out = capsys.readouterr().out
    assert "proposal (attempt 2, checked by the compiler)" in out and "post on(o, w), not holding(o)" in out
    assert "PickUp -> Load   (compatibility: established PickUp: holding(o))" in out
    grammar = interface_grammar(vh, parse_skill(vh, args.name, args.steps))
    assert backend.constraints == [grammar, grammar] and len(backend.prompts) == 2
    assert "rejected: degenerate proposal: post 'on(o, o)' relates 'o' to itself" in backend.prompts[1]


def test_suggest_with_only_bad_proposals_says_why_and_exits_1(capsys):
    from graphthink.planner.backends import ScriptedBackend

    args = argparse.Namespace(file=str(VH), name="Load(o: clothes, w: washer)", steps="WALK(w); PUTBACK(o, w)",
                              model=None)
    assert suggest(args, ScriptedBackend(["pre: holding(o)\npost: holding(o)\n"])) == 1
    err = capsys.readouterr().err
    assert "did not check; here is why" in err and err.count("attempt ") == 3 and "no effects" in err


def test_a_missing_model_directory_is_one_line_and_exit_2(tmp_path):
    r = subprocess.run([sys.executable, "-m", "compiler.cli", "suggest", str(VH), "Load(o: clothes, w: washer)",
                        "WALK(w); PUTBACK(o, w)", "--model", str(tmp_path / "none")],
                       capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert r.returncode == 2 and r.stderr.startswith("gtc suggest: error: ") and r.stderr.count("\n") == 1
    assert "no such model directory" in r.stderr
