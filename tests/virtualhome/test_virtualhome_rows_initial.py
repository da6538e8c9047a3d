"""A VirtualHome row carries the scene's initial atoms (plugged devices, the agent's posture): the GT plan reaches
the row's goal from them, and the goal-mode rewards and the GRPO pool's judge simulate from them too."""

from __future__ import annotations

import json

import pytest


@pytest.fixture(scope="module")
def tv_rows(vh):
    from graphthink.datasets.virtualhome import load_tasks, split
    from graphthink.datasets.virtualhome_rows import to_row

    train, _ = split(load_tasks())
    tasks = [t for t in train if t.family in ("Watch TV", "Change TV channel")][:6]
    return [to_row(vh, "domains/virtualhome.gt", t, f"vh-{t.id}") for t in tasks]


def _plugged_tv(rows):
    """Rows whose goal wants the television plugged in, which the scene has from the start."""
    return [r for r in rows if ("plugged", "television") in r.initial_atoms()
            and any(g["predicate"] == "plugged" for g in r.goal)]


def test_gt_plans_reach_their_goals_from_the_rows_initial_atoms(vh, tv_rows):
    from graphthink.simulate import simulate

    assert tv_rows and all(r.initial for r in tv_rows)
    rows = _plugged_tv(tv_rows)
    assert rows
    for row in rows:
        with_initial = simulate(vh, row.env_objects, row.plan_steps(), row.goal_atoms(), extra=row.initial_atoms())
        without = simulate(vh, row.env_objects, row.plan_steps(), row.goal_atoms())
        assert ("plugged", "television") not in {g.atom for g in with_initial.goal.unmet}
        assert ("plugged", "television") in {g.atom for g in without.goal.unmet}  # what the rows lacked before


def test_goal_mode_rewards_read_the_initial_column(vh, tv_rows):
    from graphthink.rewards import reward_functions
    from graphthink.simulate import simulate
    from graphthink.training.data import grpo_dataset

    row = next(r for r in _plugged_tv(tv_rows)
               if simulate(vh, r.env_objects, r.plan_steps(), r.goal_atoms(), extra=r.initial_atoms()).success)
    ds = grpo_dataset(vh, [row.model_dump()], strategy="compact")
    assert json.loads(ds[0]["initial"]) == row.initial
    steps = row.gt_plan
    other = [f'<think></think><answer>{json.dumps({"high_level": [*steps, steps[-1]]})}</answer>']  # not the GT
    kw = {k: [ds[0][k]] for k in ("env_objects", "gt_plan", "critical", "goal", "initial")}
    r_inst = reward_functions(vh, inst_mode="goal")["r_inst"]
    assert r_inst(prompts=["p"], completions=other, **kw) == [1.0]
    assert r_inst(prompts=["p"], completions=other, **{**kw, "initial": [None]}) != [1.0]
