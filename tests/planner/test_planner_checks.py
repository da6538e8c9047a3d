"""What `graphthink plan` reports: the task an instruction asks for (from the domain's templates) and each
check by its own name, so a plan that does not do the task is never called valid (issue 11)."""

from __future__ import annotations

import pytest

from graphthink.instructions import GOAL_NOT_CHECKED, GOAL_NOT_REACHED, GOAL_REACHED, check_plan, match_task
from graphthink.plan import Step
from graphthink.planner import load_objects


@pytest.fixture
def env(alfred_domain):
    return load_objects(alfred_domain, "Potato,DiningTable,Microwave,CounterTop")


def steps(*texts: str) -> list[Step]:
    return [Step.parse(t) for t in texts]


def test_instruction_matches_a_template_with_place_words_and_articles(alfred_domain, env):
    m = match_task(alfred_domain, "Put a hot potato on the dining table.", env)
    assert m is not None and m.task == "pick_heat_then_place_in_recep"
    assert dict(m.args) == {"o": "Potato", "r": "DiningTable"}
    assert m.goal_text(alfred_domain) == ["hot(Potato)", "in(Potato, DiningTable)"]


def test_no_match_for_objects_not_in_the_scene_or_free_text(alfred_domain, env):
    assert match_task(alfred_domain, "Put a hot apple on the dining table.", env) is None
    assert match_task(alfred_domain, "Dance a jig.", env) is None


def test_the_issue_plan_is_graph_and_state_valid_but_does_not_reach_the_goal(alfred_domain, env):
    checks = check_plan(alfred_domain, "Put a hot potato on the dining table.", env,
                        steps("PickupObject(Potato)", "CleanObject(Potato, Microwave)"))
    assert checks.graph and checks.objects and checks.state
    assert checks.goal == GOAL_NOT_REACHED and not checks.passed
    assert checks.goal_unmet == ("hot(Potato)", "in(Potato, DiningTable)")


def test_a_plan_that_does_the_task(alfred_domain, env):
    checks = check_plan(alfred_domain, "Put a hot potato on the dining table.", env,
                        steps("PickupObject(Potato)", "HeatObject(Potato, Microwave)",
                              "PutObject(Potato, DiningTable)"))
    assert checks.goal == GOAL_REACHED and checks.passed
    assert checks.to_json(alfred_domain)["checks"] == {"graph": True, "objects": True, "state": True, "goal": "reached"}


def test_objects_check_fails_for_an_object_not_in_the_scene(alfred_domain, env):
    checks = check_plan(alfred_domain, "Dance.", env, steps("PickupObject(Apple)"))
    assert checks.graph and not checks.objects and checks.goal == GOAL_NOT_CHECKED and not checks.passed


def test_empty_plan_passes_nothing(alfred_domain, env):
    checks = check_plan(alfred_domain, "Put a hot potato on the dining table.", env, [])
    assert not checks.graph and not checks.state and checks.goal == GOAL_NOT_REACHED
