"""`not in(o, _)`: a negative effect with a wildcard, through the checker, IR, task graph, fmt and semantics."""

from __future__ import annotations

from pathlib import Path

import pytest

from compiler import compile_file
from compiler.fmt import format_text
from compiler.taskgraph import explain
from graphthink.plan import Step
from graphthink.semantics import apply, bind, initial_state, instance_atoms, take_out

DOMAIN = """domain box "Boxes"
metaclass obj "item" = Apple, Pear
metaclass rec "place" = Table, Shelf
predicate hand_empty
predicate holding(x)
predicate exists(x)
predicate in(x, r)
exclusive hand_empty, holding
init hand_empty
subtask Pick(o: obj) "pick up the {o}" {
  pre  hand_empty, exists(o)
  post holding(o), not hand_empty, not in(o, _)
}
subtask Put(o: obj, r: rec) "put the {o} on the {r}" {
  pre  holding(o)
  post in(o, r), not holding(o), hand_empty
}
subtask Wipe(o: obj, r: rec) "wipe the {o} where it lies on the {r}" {
  pre  hand_empty, in(o, r)
  post hand_empty
}
subtask Leave(o: obj, r: rec) "leave the {o} off the {r}" {
  pre  holding(o), not in(o, r)
  post holding(o)
}
task place(o: obj, r: rec) "place" {
  say "Put {a o} on {the r}."
  goal in(o, r)
  critical Pick(o), Put(o, r)
}
"""


@pytest.fixture(scope="module")
def domain(tmp_path_factory):
    path = tmp_path_factory.mktemp("wild") / "box.gt"
    path.write_text(DOMAIN, encoding="utf-8")
    return compile_file(path)


def test_ir_keeps_the_wildcard(domain):
    post = domain.subtask_by_name["Pick"].post
    assert post[-1].text() == "not in(o, _)"
    assert [t.kind for t in post[-1].args] == ["param", "any"]


def test_task_graph_reads_the_wildcard(domain):
    # Pick leaves the object in nothing: it contradicts Wipe's in(o, r) and establishes Leave's not in(o, r).
    assert not explain(domain, "Pick", "Wipe").edge
    assert "violated" in {c.status for c in explain(domain, "Pick", "Wipe").checks}
    leave = explain(domain, "Pick", "Leave")
    assert leave.edge and {c.literal: c.status for c in leave.checks}["not in(o, r)"] == "established"
    assert explain(domain, "Put", "Wipe").edge


def test_fmt_round_trips_the_wildcard():
    once = format_text(DOMAIN, "box.gt")
    assert "not in(o, _)" in once and format_text(once, "box.gt") == once


def test_semantics_take_the_object_out(domain):
    env = {"obj": ["Apple"], "rec": ["Table", "Shelf"]}
    state = initial_state(domain, env)
    for step in (Step("Pick", ("Apple",)), Step("Put", ("Apple", "Table")), Step("Pick", ("Apple",))):
        b = bind(domain, step)
        assert b.ok
        state = apply(state, b.binding)
    assert not state.holds(("in", "Apple", "Table"))  # one apple: picked up again, it is on the table no more


def test_semantics_count_instances(domain):
    """Two apples (a goal `in(Apple, Table) * 2` says so): the second pick takes the one still unplaced."""
    env = {"obj": ["Apple"], "rec": ["Table"]}
    state = initial_state(domain, env, instance_atoms([(("in", "Apple", "Table"), 2, True)]))
    for step in (Step("Pick", ("Apple",)), Step("Put", ("Apple", "Table")),
                 Step("Pick", ("Apple",)), Step("Put", ("Apple", "Table"))):
        b = bind(domain, step)
        assert b.ok
        state = apply(state, b.binding)
    assert state.holds(("in", "Apple", "Table"), 2)
    counts = {("exists", "Apple"): 2, ("in", "Apple", "Table"): 2}
    take_out(counts, ("in", "Apple", "_"))
    assert counts[("in", "Apple", "Table")] == 1


def test_shipped_pickup_uses_it():
    d = compile_file(Path(__file__).resolve().parents[2] / "domains" / "alfred.gt")
    assert "not in(o, _)" in [lit.text() for lit in d.subtask_by_name["PickupObject"].post]


def test_simulator_applies_the_wildcard(domain):
    """simulate() and Simulator.executable progress states through semantics.apply, so `not in(o, _)` holds."""
    from graphthink.simulate import GoalAtom, Simulator, simulate

    env = {"obj": ["Apple"], "rec": ["Table", "Shelf"]}
    moved = [Step("Pick", ("Apple",)), Step("Put", ("Apple", "Table")), Step("Pick", ("Apple",))]
    trace = simulate(domain, env, [*moved, Step("Put", ("Apple", "Shelf"))],
                     [GoalAtom(("in", "Apple", "Shelf")), GoalAtom(("in", "Apple", "Table"), positive=False)])
    assert trace.success and not trace.final.holds(("in", "Apple", "Table"))
    sim = Simulator(domain, env)
    ready = sim.executable(sim.advance(moved))
    assert Step("Leave", ("Apple", "Table")) in ready  # `not in(Apple, Table)` holds once the apple is picked again


def test_simulate_counts_a_goals_instances(domain):
    """A counted goal `in(Apple, Table) * 2` says there are two apples: the second pick takes the unplaced one."""
    from graphthink.simulate import GoalAtom, simulate

    env = {"obj": ["Apple"], "rec": ["Table"]}
    twice = [Step("Pick", ("Apple",)), Step("Put", ("Apple", "Table"))] * 2
    assert simulate(domain, env, twice, [GoalAtom(("in", "Apple", "Table"), 2)]).success
