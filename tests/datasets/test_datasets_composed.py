"""Composed training rows: joined parts and chains (an object put in a container, the container moved)."""

from __future__ import annotations

from itertools import pairwise

import pytest

from graphthink.datasets.compose import generate_composed
from graphthink.datasets.text import words
from graphthink.datasets.world_check import run_in_semantics
from graphthink.domain import REPO_ROOT, load_domain
from graphthink.plan import Step
from graphthink.simulate import GoalAtom


def _parts(row) -> list[dict[str, str]]:
    parts: dict[int, dict[str, str]] = {}
    for key, value in row.task_args.items():
        j, name = key.split(".")
        parts.setdefault(int(j), {})[name] = value
    return [parts[j] for j in sorted(parts)]


def _chains(row) -> list[tuple[dict[str, str], dict[str, str]]]:
    """Consecutive parts where the first's receptacle is the container the second moves, with one object."""
    ps = _parts(row)
    return [(a, b) for a, b in pairwise(ps) if "m" in b and a.get("r") == b["m"]
            and a.get("o") == b["o"]]


@pytest.fixture(scope="module")
def chained():
    return list(generate_composed(10, seed=3, parts=(1, 2), progress=False, chain=1.0))


def test_every_clause_is_a_chain_that_moves_the_container_it_filled(chained):
    for row in chained:
        chains = _chains(row)
        assert len(chains) == len(_parts(row)) // 2, row.task_args
        steps = [Step.parse(s) for s in row.gt_plan]
        for _, tail in chains:
            filled = steps.index(Step("PutPickObject", (tail["o"], tail["m"])))
            carried = steps.index(Step("PutObject", (tail["m"], tail["r"])))
            assert filled < carried, row.gt_plan
            assert row.instruction.lower().count(words(tail["m"])) >= 2, row.instruction  # two clauses


def test_chain_goals_hold_in_the_semantics(chained):
    domain = load_domain(REPO_ROOT / "domains" / "alfred.gt")
    for row in chained:
        goal = tuple(GoalAtom.from_json(g) for g in row.goal)
        assert run_in_semantics(domain, row.env_objects, [Step.parse(s) for s in row.gt_plan], goal).success


def test_no_chain_unless_asked():
    rows = list(generate_composed(6, seed=3, parts=(2,), progress=False))
    assert all(not _chains(r) for r in rows)
    objects = [[p["o"] for p in _parts(r)] for r in rows]
    assert all(len(set(o)) == len(o) for o in objects)


@pytest.fixture(scope="module")
def doubled():
    return list(generate_composed(10, seed=4, parts=(1, 2), progress=False, chain=0.5, double=1.0))


def test_double_treatments_bind_one_object_and_both_hold_in_the_world_plan(doubled):
    """Every treated object gets two treatments (cleaned and heated, or cleaned and cooled), both in the plan."""
    pairs = 0
    for row in doubled:
        parts = _parts(row)
        steps = [Step.parse(s) for s in row.gt_plan]
        objects = [p["o"] for p in parts]
        for o in set(objects):
            done = {s.action for s in steps if s.args[:1] == (o,)}
            if "CleanObject" in done:
                assert done & {"HeatObject", "CoolObject"}, (o, row.gt_plan)
                assert objects.count(o) >= 2, row.task_args
                pairs += 1
        assert not any({"HeatObject", "CoolObject"} <= {s.action for s in steps if s.args[:1] == (o,)}
                       for o in objects), row.gt_plan
    assert pairs >= 5


def test_fused_chains_are_said_in_one_clause():
    rows = list(generate_composed(8, seed=5, parts=(1,), progress=False, chain=1.0, fuse=1.0))
    chains = [(row, tail) for row in rows for _, tail in _chains(row)]
    assert len(chains) >= 5  # a look-at part is never chained
    for row, tail in chains:
        assert row.instruction.lower().count(words(tail["m"])) == 1, row.instruction
        assert words(tail["r"]) in row.instruction.lower()



def test_slice_clauses_say_the_slicing_of_the_whole_object():
    rows = list(generate_composed(30, seed=5, progress=False, chain=0.5, slice_say=1.0))
    sliced = [r for r in rows if any(s.startswith("SliceObject(") for s in r.gt_plan)]
    assert sliced
    for row in sliced:
        text = row.instruction.lower()
        for step in (Step.parse(s) for s in row.gt_plan):
            if step.action == "SliceObject":
                assert words(step.args[0]) in text, row.instruction  # "cut a potato", not only "potato slice"
        assert any(w in text for w in ("cut ", "slice up", "knife")), row.instruction


def test_cut_first_slices_every_whole_in_one_knife_session_and_reaches_the_goal():
    domain = load_domain(REPO_ROOT / "domains" / "alfred.gt")
    rows = list(generate_composed(16, seed=5, parts=(2, 3), progress=False, chain=0.5, cut_first=1.0))
    led = [r for r in rows if sum(s.startswith("SliceObject(") for s in r.gt_plan) >= 2]
    assert led
    for row in led:
        steps = [Step.parse(s) for s in row.gt_plan]
        cuts = [i for i, s in enumerate(steps) if s.action == "SliceObject"]
        assert cuts == list(range(1, len(cuts) + 1)), row.gt_plan  # right after the one knife pickup
        assert steps[0] == Step("PickupObject", (steps[1].args[1],))
        assert steps[len(cuts) + 1].action == "PutObject" and steps[len(cuts) + 1].args[0] == steps[0].args[0]
        assert sum(s.action == "PickupObject" and s.args[0] in ("Knife", "ButterKnife") for s in steps) == 1
        first = row.instruction.split(";")[0].split(".")[0].lower()
        assert all(words(steps[i].args[0]) in first for i in cuts), row.instruction  # the lead names each whole
        goal = tuple(GoalAtom.from_json(g) for g in row.goal)
        assert run_in_semantics(domain, row.env_objects, steps, goal).success


def test_a_phrasal_verb_takes_its_pronoun_inside():
    """"warm it up", never "warm up it", wherever a double treatment says the second verb on `it`."""
    import random

    from graphthink.datasets.compose import CLEAN, HEAT, _say_double

    said = [_say_double((CLEAN, HEAT), {"o": "Potato", "r": "CounterTop"}, random.Random(seed))
            for seed in range(200)]
    assert not any("warm up it" in s for s in said)
    assert any("warm it up" in s for s in said) and any("heat it" in s for s in said)
