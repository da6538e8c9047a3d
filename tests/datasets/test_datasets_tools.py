"""Tools in GT plans: each row slices with a knife drawn among the scene's, not always the search's first."""

from __future__ import annotations

import random
from collections import Counter
from dataclasses import replace

import pytest

from graphthink.datasets import generate, spec_for, split_floor_plans
from graphthink.datasets.compose import generate_composed
from graphthink.datasets.scene import scene
from graphthink.datasets.tasks import draw_tools, plan_for_goal, tool_classes
from graphthink.datasets.world_check import run_in_semantics
from graphthink.domain import resource
from graphthink.plan import Step
from graphthink.simulate import GoalAtom

KNIVES = ("ButterKnife", "Knife")


def _knives(plan: list[str]) -> list[str]:
    return [s[:-1].split(", ")[-1] for s in plan if s.startswith("SliceObject(")]


@pytest.fixture(scope="module")
def kitchen():
    """A train kitchen with both knives."""
    for fp in split_floor_plans("train"):
        sc = scene(str(resource("domains/alfred.gt")), fp)
        if sorted(sc.env_objects.get("knife", [])) == list(KNIVES) and "Apple" in sc.env_objects["obj"]:
            return sc
    raise AssertionError("no train kitchen with both knives and an apple")


def test_the_knife_is_the_only_tool_class_and_both_knives_get_drawn(kitchen):
    assert tool_classes(kitchen) == ("knife",)  # HeatObject's `s: spec = Microwave` is a target, not a tool
    unused = Counter(draw_tools(kitchen, random.Random(i)).unused_tools for i in range(40))
    assert set(unused) == {frozenset({"ButterKnife"}), frozenset({"Knife"})}


def test_the_plan_leaves_the_unused_knife_alone_unless_the_goal_names_it(kitchen):
    slice_apple = (GoalAtom(("sliced", "Apple")),)
    for knife in KNIVES:
        other = next(k for k in KNIVES if k != knife)
        plan = plan_for_goal(slice_apple, replace(kitchen, unused_tools=frozenset({other})))
        assert plan is not None and [s.args[1] for s in plan if s.action == "SliceObject"] == [knife]
        assert all(other not in s.args for s in plan)
    put_away = (GoalAtom(("in", "ButterKnife", "CounterTop")),)
    plan = plan_for_goal(put_away, replace(kitchen, unused_tools=frozenset({"ButterKnife"})))
    assert plan is not None and plan[0].args == ("ButterKnife",)


def test_alfred_rows_slice_with_both_knives_and_first_keeps_the_old_data():
    drawn = list(generate(spec_for("train"), 120, seed=1, progress=False))
    first = list(generate(replace(spec_for("train"), draw_tools=False), 120, seed=1, progress=False))
    assert Counter(k for r in first for k in _knives(r.gt_plan)).keys() == {"ButterKnife"}
    assert Counter(k for r in drawn for k in _knives(r.gt_plan)).keys() == set(KNIVES)
    changed = [(a, b) for a, b in zip(first, drawn, strict=True) if a != b]
    assert changed
    for a, b in changed:  # only the knife of the plan differs
        assert a.model_copy(update={"gt_plan": b.gt_plan}) == b
        assert [s.replace("ButterKnife", "Knife") for s in a.gt_plan] == b.gt_plan


def test_a_composed_row_slices_with_one_knife_and_reaches_its_goal():
    rows = list(generate_composed(24, seed=5, parts=(2, 3), progress=False, chain=0.5, cut_first=0.5))
    sliced = [r for r in rows if _knives(r.gt_plan)]
    assert {_knives(r.gt_plan)[0] for r in sliced} == set(KNIVES)
    domain = scene(str(resource("domains/alfred.gt")), sliced[0].floor_plan).domain
    for row in sliced:
        assert len(set(_knives(row.gt_plan))) == 1, row.gt_plan
        goal = tuple(GoalAtom.from_json(g) for g in row.goal)
        assert run_in_semantics(domain, row.env_objects, [Step.parse(s) for s in row.gt_plan], goal).success
