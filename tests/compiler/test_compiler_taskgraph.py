"""The task graph of domains/alfred.gt against the paper's facts, the indexed vs naive construction,
overrides, explain(), and parser details (error recovery, escapes, non-ASCII text, comments)."""

from __future__ import annotations

import itertools
import tempfile
from pathlib import Path

import pytest
from gt_strategies import domain_tokens, render
from hypothesis import HealthCheck, given, settings

from compiler import check_file, compile_file
from compiler.syntax import parse_text
from compiler.taskgraph import build_edges, build_edges_naive, explain, universe_of
from gtdomain.ir import Domain

REPO = Path(__file__).resolve().parents[2]
ALFRED = REPO / "domains" / "alfred.gt"

# Table 3 (tab:case_long) of the paper, as subtask sequences.
GRAPHTHINK_PLAN = ["PickupObject", "SliceObject", "PutObject", "PickupObject", "CleanObject", "PutPickObject",
                   "PutObject", "PickupObject", "HeatObject", "PutPickObject", "PutObject"]
GRPO_NO_GRAPH_PLAN = ["PickupObject", "PickupObject", "HeatObject", "PutObject", "PickupObject", "PickupObject",
                      "SliceObject", "PutObject", "PickupObject", "CleanObject", "PutObject", "PutObject", "PutObject"]
SFT_PLAN = ["PickupObject", "SliceObject", "PutObject", "PutObject", "PickupObject", "HeatObject", "PutPickObject",
            "PutObject"]


@pytest.fixture(scope="module")
def alfred() -> Domain:
    return compile_file(ALFRED)


def invalid_steps(domain: Domain, plan: list[str]) -> list[tuple[str, str]]:
    return [(a, b) for a, b in itertools.pairwise(plan) if (a, b) not in domain.edge_set]


def compile_text(text: str) -> tuple[Domain | None, list]:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "d.gt"
        path.write_text(text, encoding="utf-8")
        domain, diags, _ = check_file(path)
    return domain, diags


# ---- the paper's facts ---------------------------------------------------------------------------
def test_twelve_subtask_nodes(alfred):
    assert len(alfred.subtasks) == 12
    assert [s.label for s in alfred.subtasks][:3] == ["A", "B", "C"]


def test_no_double_pickup_or_double_put(alfred):
    assert ("PickupObject", "PickupObject") not in alfred.edge_set
    assert ("PutObject", "PutObject") not in alfred.edge_set
    assert ("PickupObject", "PutObject") in alfred.edge_set
    assert ("PutObject", "PickupObject") in alfred.edge_set


def test_slice_needs_the_knife_in_hand(alfred):
    into_slice = {a for a, b in alfred.edge_set if b == "SliceObject"}
    assert "PickupObject" in into_slice
    assert not into_slice & {"PutObject", "PutPickObject"}
    tr = explain(alfred, "PickupObject", "SliceObject")
    assert tr.edge and tr.binding == {"target.k": "source.o"}  # the picked-up object is the knife
    tr = explain(alfred, "PutObject", "SliceObject")
    assert not tr.edge
    assert any(c.literal == "holding(k)" and c.status == "violated" for c in tr.checks)
    # Opening a door leaves the hand as it was (ALFRED opens with a knife in hand too).
    assert explain(alfred, "OpenObject", "SliceObject").origin == "allow"


def test_putpick_semantics(alfred):
    tr = explain(alfred, "PutPickObject", "PutObject")
    assert tr.edge and tr.binding == {"target.o": "source.m"}  # what is put next is the container held
    assert ("PutPickObject", "PutPickObject") not in alfred.edge_set
    assert ("PutPickObject", "PickupObject") not in alfred.edge_set


def test_table3_graphthink_plan_is_a_path(alfred):
    assert invalid_steps(alfred, GRAPHTHINK_PLAN) == []


def test_table3_baselines_are_not_paths(alfred):
    # "invalid consecutive pickup/put transitions" (GRPO w/o task graph rewards), "invalid consecutive put" (SFT)
    assert set(invalid_steps(alfred, GRPO_NO_GRAPH_PLAN)) == {("PickupObject", "PickupObject"),
                                                               ("PutObject", "PutObject")}
    assert invalid_steps(alfred, SFT_PLAN) == [("PutObject", "PutObject")]


# ---- indexed construction == all pairs -----------------------------------------------------------
def edge_keys(edges) -> set:
    return {(e.source, e.target, e.origin, tuple(sorted(e.binding.items()))) for e in edges}


def test_indexed_equals_naive_on_alfred(alfred):
    u = universe_of(alfred)
    indexed = build_edges(u, alfred.subtasks, alfred.overrides)
    assert edge_keys(indexed) == edge_keys(build_edges_naive(u, alfred.subtasks, alfred.overrides))
    assert edge_keys(indexed) == edge_keys(alfred.edges)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(domain_tokens())
def test_indexed_equals_naive_on_random_domains(tokens):
    domain, diags = compile_text(render(tokens))
    assert domain is not None, [d.message for d in diags if d.is_error]
    u = universe_of(domain)
    naive = build_edges_naive(u, domain.subtasks, domain.overrides)
    assert edge_keys(build_edges(u, domain.subtasks, domain.overrides)) == edge_keys(naive)
    assert edge_keys(domain.edges) == edge_keys(naive)


# ---- overrides and explain -----------------------------------------------------------------------
TOY = """domain toy "overrides"
metaclass obj = Apple
predicate free
predicate has(x)
exclusive free, has
init free
subtask Take(o: obj) "take the {o}" {
  pre  free
  post has(o), not free
}
subtask Drop(o: obj) "drop the {o}" {
  pre  has(o)
  post free, not has(o)
}
subtask Look() "look" {
  pre  none
  post none_seen
}
predicate none_seen
"""


def toy(extra: str = "") -> Domain:
    domain, diags = compile_text(TOY + extra)
    assert domain is not None, [d.message for d in diags]
    return domain


def test_overrides():
    base = toy()
    assert ("Take", "Drop") in base.edge_set and ("Take", "Take") not in base.edge_set
    assert ("Drop", "Look") in base.edge_set  # no preconditions: may follow anything
    forbid = toy('forbid Take -> Drop "not today"\n')
    assert ("Take", "Drop") not in forbid.edge_set and ("Drop", "Take") in forbid.edge_set
    allow = toy('allow Take -> Take "juggling"\n')
    assert ("Take", "Take") in allow.edge_set
    assert next(e for e in allow.edges if (e.source, e.target) == ("Take", "Take")).origin == "allow"
    star = toy("allow Look -> *\nforbid * -> Look\n")
    assert {("Look", s) for s in ("Take", "Drop")} <= star.edge_set
    assert not any(b == "Look" for _, b in star.edge_set)  # forbid wins, even over allow
    tr = explain(star, "Take", "Look")
    assert not tr.edge and tr.origin == "forbid" and "forbid * -> Look" in tr.reason


def test_explain_binding_and_failing_precondition():
    d = toy()
    tr = explain(d, "Take", "Drop")
    assert tr.edge and tr.binding == {"target.o": "source.o"}
    assert [c.status for c in tr.checks] == ["established"]
    tr = explain(d, "Take", "Take")
    assert not tr.edge
    assert tr.checks[0].literal == "free" and tr.checks[0].status == "violated"
    assert "has(o)" in tr.checks[0].by or "not free" in tr.checks[0].by


# ---- parser details ------------------------------------------------------------------------------
def test_parse_errors_recover_per_declaration():
    text = ('domain d "x"\npredicate p(x "unclosed\nsubtask A() "a" {\n  pre p(\n}\n'
            "metaclass m = A B\ntask t() {\n  say 'single'\n}\n")
    tree, diags = parse_text(text, "f.gt")
    assert tree is None
    lines = [d.span.line for d in diags]
    assert len(diags) >= 4 and lines == sorted(lines)
    assert {2, 6, 8} <= set(lines)


def test_string_escapes_and_non_ascii():
    text = ('domain d "Küche \\"quoted\\" tab\\tnew\\nline back\\\\slash \\u00e9 🍅"\n'
            'metaclass obj "Gegenstände" = Äpfel, Café\n'
            'predicate has(x) "hält {x} — ✓"\n'
            'subtask Nimm(o: obj) "nimm {the o} // not a comment # neither" {\n  pre none\n  post has(o)\n}\n')
    domain, diags = compile_text(text)
    assert domain is not None, diags
    assert domain.description == 'Küche "quoted" tab\tnew\nline back\\slash é 🍅'
    assert domain.metaclass_by_name["obj"].members == ("Äpfel", "Café")
    assert domain.subtasks[0].template == "nimm {the o} // not a comment # neither"
    assert domain.predicates[0].gloss == "hält {x} — ✓"


def test_comments_everywhere():
    text = ("# hash comment\n// slash comment\ndomain d \"x\" // trailing\nmetaclass c = A, // mid-list\n  B\n"
            "predicate p(x) # trailing hash\nsubtask S(x: c) \"s\" { // header\n  // inside\n  pre none\n"
            "  post p(x) // effect\n} // after\n")
    tree, diags = parse_text(text, "f.gt")
    assert diags == [] and tree is not None
    assert [c.line for c in tree.comments] == [1, 2, 3, 4, 6, 7, 8, 10, 11]
    domain, diags = compile_text(text)
    assert domain is not None and domain.metaclass_by_name["c"].members == ("A", "B")
