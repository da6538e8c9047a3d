"""Task-graph search: shortest, graph-valid, deterministic; A* agrees with breadth-first search."""

from __future__ import annotations

import pytest

from graphthink.datasets.affordances import alfred_affordances
from graphthink.domain import load_domain
from graphthink.search import astar_plan, beam_plan, graph_valid, make_problem, shortest_plan
from graphthink.simulate import GoalAtom

ENV = {"obj": ["Apple", "AppleSliced", "Knife", "Potato", "PotatoSliced", "Tomato", "TomatoSliced", "Fork"],
       "rec": ["CounterTop", "DiningTable", "Shelf", "SinkBasin", "Microwave", "Fridge", "Cabinet"],
       "mov": ["Bowl", "Pan", "Plate"], "spec": ["Microwave", "Fridge", "SinkBasin"], "fixture": ["Faucet"]}

GOALS = {
    "heat_place": [GoalAtom(("hot", "Potato")), GoalAtom(("in", "Potato", "CounterTop"))],
    "two": [GoalAtom(("in", "Apple", "Plate"), 2)],
    "sliced_clean_movable": [GoalAtom(("clean", "TomatoSliced")), GoalAtom(("in", "TomatoSliced", "Bowl")),
                             GoalAtom(("in", "Bowl", "Shelf"))],
    "paper_example": [GoalAtom(("clean", "TomatoSliced")), GoalAtom(("in", "TomatoSliced", "Bowl")),
                      GoalAtom(("in", "Bowl", "Shelf")), GoalAtom(("hot", "Potato")),
                      GoalAtom(("in", "Potato", "Pan")), GoalAtom(("in", "Pan", "DiningTable"))],
}


@pytest.fixture(scope="module")
def domain():
    return load_domain()


def _problem(domain, goal):
    return make_problem(domain, ENV, goal, allowed=alfred_affordances().allowed, prefer=("CounterTop",))


@pytest.mark.parametrize("name", sorted(GOALS))
def test_astar_is_shortest_and_graph_valid(domain, name):
    p = _problem(domain, GOALS[name])
    a = astar_plan(p)
    assert a.found and graph_valid(domain, a.plan) and a.plan[0].action in domain.start_subtasks
    if name != "paper_example":  # breadth-first search is slower; its length is the reference
        assert len(shortest_plan(p).plan) == len(a.plan)
    assert a.plan == astar_plan(_problem(domain, GOALS[name])).plan  # deterministic


def test_paper_example_plan(domain):
    plan = [s.text() for s in astar_plan(_problem(domain, GOALS["paper_example"])).plan]
    assert len(plan) == 11  # the paper's Table "long-horizon case": 11 subtasks
    assert plan.index("PickupObject(Knife)") < plan.index("SliceObject(Tomato, Knife)") < plan.index(
        "PickupObject(TomatoSliced)")
    assert "HeatObject(Potato, Microwave)" in plan and "CleanObject(TomatoSliced, SinkBasin)" in plan


def test_defaults_without_affordances(domain):
    p = make_problem(domain, ENV, GOALS["heat_place"])
    assert [s.text() for s in astar_plan(p).plan] == [
        "PickupObject(Potato)", "HeatObject(Potato, Microwave)", "PutObject(Potato, CounterTop)"]


def test_unreachable_goal(domain):
    p = _problem(domain, [GoalAtom(("hot", "Fork"))])  # a fork is not heatable
    assert not astar_plan(p).found and not shortest_plan(p, max_depth=4).found


def test_beam_search_is_a_weaker_baseline(domain):
    p = _problem(domain, GOALS["paper_example"])
    greedy = beam_plan(p, width=1)
    wide = beam_plan(p, width=8)
    assert wide.found and graph_valid(domain, wide.plan) and len(wide.plan) >= 11
    assert greedy.found or greedy.partial  # a stranded greedy search still returns its best partial plan
