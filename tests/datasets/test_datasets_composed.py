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
