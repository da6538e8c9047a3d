"""The VirtualHome adapter: real simulator (virtualhome-eval's ScriptExecutor) on a shipped scene graph."""

from __future__ import annotations

import pytest

from graphthink.envs.virtualhome.env import VirtualHomeEnv
from graphthink.envs.virtualhome.goals import Goal
from graphthink.envs.virtualhome.resources import VirtualHomeDataError, load_graphs, load_program, task_goals

LAUNDRY = "27_2"  # Wash clothes: soap and a jacket into washing_machine (1001), switched on


@pytest.fixture()
def env() -> VirtualHomeEnv:
    return VirtualHomeEnv(load_graphs(LAUNDRY)["init_graph"])


def test_gt_program_executes_and_satisfies_goal(env):
    _, _, lines = load_program(LAUNDRY)
    goal = Goal.from_vh_goal(task_goals()["Wash clothes"][LAUNDRY]["vh_goal"])
    assert goal.unmet(env.graph(), env.executed())  # not satisfied before acting
    results = [env.step(line) for line in lines]
    assert all(r.ok for r in results), [r for r in results if not r.ok]
    assert goal.unmet(env.graph(), env.executed()) == []


def test_observation_follows_the_graph(env):
    env.step("[WALK] <soap> (1002)")
    env.step("[GRAB] <soap> (1002)")
    obs = env.observe()
    assert obs.holding == ("soap.1002",)
    assert "soap.1002" in obs.close
    assert obs.room.startswith("dining_room")


@pytest.mark.parametrize("line, category", [
    ("WALK kitchen", "parsing"),
    ("[FLY] <soap> (1002)", "hallucination"),
    ("[GRAB] <soap> (99999)", "hallucination"),
    ("[GRAB] <cup> (1002)", "hallucination"),  # id 1002 is a soap
    ("[PUTBACK] <soap> (1002)", "argument_count"),
    ("[GRAB] <soap> (1002)", "missing_step"),  # not close to it
])
def test_errors_are_classified(env, line, category):
    res = env.step(line)
    assert not res.ok and res.category == category and res.message


def test_affordance_and_additional_step(env):
    assert env.step("[WALK] <washing_machine> (1001)").ok
    assert env.step("[GRAB] <washing_machine> (1001)").category == "affordance"
    assert env.step("[OPEN] <washing_machine> (1001)").ok
    assert env.step("[OPEN] <washing_machine> (1001)").category == "additional_step"


def test_failed_step_leaves_state_unchanged(env):
    before = env.graph()
    assert not env.step("[GRAB] <soap> (1002)").ok
    assert env.graph() == before and env.executed() == ()


def test_unknown_program_is_a_clear_error():
    with pytest.raises(VirtualHomeDataError, match="no VirtualHome program"):
        load_graphs("nope_1")
