"""r_sim (training/sim_reward.py): a train-side row's task is found again from its id, and a plan scores 1 exactly
when the simulator says it reaches that task's goal."""

from __future__ import annotations

import json
from itertools import islice

import pytest

from graphthink.datasets.virtualhome_rows import rows, train_side_task
from graphthink.envs.virtualhome.runner import run_plan
from graphthink.plan import Step
from graphthink.training.data import grpo_dataset
from graphthink.training.sim_reward import SimulatorReward


def _answer(steps) -> str:
    return f'<think></think><answer>{json.dumps({"high_level": list(steps)})}</answer>'


@pytest.fixture(scope="module")
def train_rows(vh):
    return list(islice(rows(vh, "domains/virtualhome.gt", "train"), 6))


def test_train_side_rows_find_their_task_again(train_rows):
    kinds = {r.id.rsplit("-", 1)[1] for r in train_rows}
    assert "annotated" in kinds and len(kinds) > 1  # the first task and its augmented variants
    for row in train_rows:
        task = train_side_task(row.id)
        assert task is not None, row.id
        assert task.instruction == row.instruction
        if not row.id.endswith("+reorder"):  # a reordered row is its task with another order of the steps
            assert list(task.gt_plan) == row.gt_plan
    assert train_side_task("vh-test-27_2") is None and train_side_task("vh-train-0001-nope-annotated") is None


def test_r_sim_is_the_simulators_judgement(vh, train_rows):
    reward = SimulatorReward(vh)
    row = train_rows[0]
    task = train_side_task(row.id)
    partial = next(row.gt_plan[:k] for k in range(len(row.gt_plan) - 1, 0, -1)
                   if not (r := run_plan(vh, [Step.parse(s) for s in row.gt_plan[:k]], task.init_graph(),
                                         task.goal_spec())).success and not r.class_success)
    ids = [row.id] * 4 + ["vh-test-27_2"]
    got = reward(completions=[_answer(row.gt_plan), _answer(partial), "no answer", _answer(["Fly(cup)"]),
                              _answer(row.gt_plan)], row_id=ids)
    assert got == [1.0, 0.0, 0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match="row_id"):
        reward(completions=[_answer(row.gt_plan)])


def test_grpo_dataset_carries_the_row_id(vh, train_rows):
    ds = grpo_dataset(vh, [r.model_dump() for r in train_rows], strategy="compact")
    assert sorted(ds["row_id"]) == sorted(r.id for r in train_rows)

