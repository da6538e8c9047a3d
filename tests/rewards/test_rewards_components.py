"""Every reward branch on hand-made completions, against hand-computed values (paper 3.1.3)."""

from __future__ import annotations

import json

import pytest

from graphthink.domain import load_domain
from graphthink.rewards import Rewards, RewardScorer, score

ENV = {
    "obj": ["Apple", "Egg", "Knife", "Potato", "Tomato", "TomatoSliced"],
    "rec": ["Cabinet", "CounterTop", "Fridge", "Microwave", "SinkBasin"],
    "mov": ["Bowl", "Plate"],
    "spec": ["DeskLamp", "Fridge", "Microwave", "SinkBasin"],
}
GT = ["PickupObject(Potato)", "HeatObject(Potato, Microwave)", "PutObject(Potato, CounterTop)"]
CRIT = ["HeatObject(Potato, _)", "PutObject(Potato, CounterTop)"]
HEAT = "pick_heat_then_place_in_recep"


@pytest.fixture(scope="module")
def domain():
    return load_domain()


def answer(steps, think="reason") -> str:
    return f"<think>{think}</think><answer>{json.dumps({'high_level': steps})}</answer>"


def r(domain, completion, env=ENV, gt=GT, critical=CRIT, task_type=HEAT, mode="two_stage") -> Rewards:
    return score(domain, completion, env, gt, critical, task_type, inst_mode=mode)


# ---------------------------------------------------------------- R_fmt

@pytest.mark.parametrize(("text", "fmt"), [
    (answer(GT), 1.0),
    ("  \n<think>a</think>\n <answer> " + json.dumps({"high_level": GT}) + " </answer>\n", 1.0),
    ('<think>x</think><answer>{"high_level": "PickupObject(Potato)"}</answer>', 1.0),  # key present, not a list
    ("<think>x</think><answer>PickupObject(Potato), PutObject(Potato, CounterTop)</answer>", 0.5),  # not JSON
    ('<think>x</think><answer>["PickupObject(Potato)"]</answer>', 0.5),  # JSON, not an object
    ('<think>x</think><answer>{"plan": ["PickupObject(Potato)"]}</answer>', 0.5),  # object without the key
    ('<think>x</think><answer>{"high_level": []} trailing</answer>', 0.5),  # JSON followed by text
    ('<think>x</think><answer>' + "[" * 100_000 + "]" * 100_000 + "</answer>", 0.0),  # past the 20 kB cap
    ('<think>x</think><answer>' + "[" * 5_000 + "]" * 5_000 + "</answer>", 0.5),  # deep nesting, no crash
    ('<answer>{"high_level": []}</answer>', 0.0),  # no <think>
    ('<think>x</think><answer>{"high_level": []}</answer> Hope this helps!', 0.0),  # text after </answer>
    ("<think>x<answer>{}</answer>", 0.0),  # unclosed think
    ("", 0.0),
    ("   ", 0.0),
    ("PickupObject(Potato), HeatObject(Potato)", 0.0),
])
def test_format_reward(domain, text, fmt):
    assert r(domain, text).fmt == fmt


def test_format_only_completion_scores_nothing_else(domain):
    assert r(domain, '<think>x</think><answer>{"high_level": "PickupObject(Potato)"}</answer>') == \
        Rewards(1.0, 0.0, 0.0, 0.0)
    assert r(domain, "<think>x</think><answer>not json</answer>") == Rewards(0.5, 0.0, 0.0, 0.0)


def test_plan_without_xml_still_earns_the_plan_rewards(domain):
    """The plan contract reads a loose <answer> too: only R_fmt is lost."""
    assert r(domain, "<answer>" + json.dumps({"high_level": GT}) + "</answer>") == Rewards(0.0, 1.0, 1.0, 1.0)
    assert r(domain, answer(GT) + " done.") == Rewards(0.0, 1.0, 1.0, 1.0)


def test_conversational_and_plain_completions_score_the_same(domain):
    plain = r(domain, answer(GT))
    assert r(domain, [{"role": "assistant", "content": answer(GT)}]) == plain
    assert r(domain, {"role": "assistant", "content": answer(GT)}) == plain
    assert plain == Rewards(1.0, 1.0, 1.0, 1.0)
    assert plain.total == 4.0


# ---------------------------------------------------------------- R_node

def test_node_all_valid_with_defaults_filled(domain):
    # obj {Potato}, spec {Microwave (default)}, rec {CounterTop}: all in the environment
    assert r(domain, answer(["PickupObject(Potato)", "HeatObject(Potato)", "PutObject(Potato, CounterTop)"])).node == 1


def test_node_unknown_object_takes_the_unions_first_class(domain):
    # obj {Potato} 1/1, heatable {Potato} 1/1, spec {Microwave} 1/1, rec {Banana} 0/1 -> (1 + 1 + 1 + 0) / 4
    got = r(domain, answer(["PickupObject(Potato)", "HeatObject(Potato)", "PutObject(Potato, Banana)"]))
    assert got.node == pytest.approx(3 / 4)


def test_node_object_absent_from_the_scene(domain):
    env = {**ENV, "obj": ["Egg", "Knife", "Potato"]}  # no Apple here
    # obj {Apple} 0/1, rec {CounterTop} 1/1 -> 0.5
    assert r(domain, answer(["PickupObject(Apple)", "PutObject(Apple, CounterTop)"]), env=env).node == 0.5


def test_node_rate_within_a_class_and_renormalised_weights(domain):
    # obj {Lemon, Potato}: 1/2; rec {CounterTop}: 1/1; classes present: 2 -> (0.5 + 1) / 2
    plan = ["PickupObject(Lemon)", "PutObject(Lemon, CounterTop)", "PickupObject(Potato)",
            "PutObject(Potato, CounterTop)"]
    assert r(domain, answer(plan)).node == 0.75


def test_node_objects_form_a_set(domain):
    # duplicates count once: obj {Lemon, Potato} = 1/2 (a multiset would give 3/5), rec {CounterTop} = 1
    plan = ["PickupObject(Lemon)", "PutObject(Lemon, CounterTop)", "PickupObject(Potato)",
            "PutObject(Potato, CounterTop)", "PickupObject(Potato)"]
    assert r(domain, answer(plan)).node == 0.75


def test_node_union_class_follows_the_environment(domain):
    plan = answer(["PickupObject(Bowl)", "PutObject(Bowl, CounterTop)"])
    assert r(domain, plan).node == 1.0  # Bowl fills obj|mov and is listed under mov
    # Bowl absent: its domain class (mov) is charged, mov 0/1, rec 1/1
    assert r(domain, plan, env={**ENV, "mov": ["Plate"]}).node == 0.5


def test_node_default_argument_can_be_invalid(domain):
    env = {**ENV, "spec": ["FloorLamp"]}
    assert r(domain, answer(["ToggleObject()"]), env=env).node == 0.0  # defaults to DeskLamp, absent here
    assert r(domain, answer(["ToggleObject(FloorLamp)"]), env=env).node == 1.0


def test_node_ignores_steps_that_are_not_nodes(domain):
    # Fly(Banana) is no subtask; PutObject(Potato) lacks its receptacle: neither carries objects
    assert r(domain, answer(["Fly(Banana)", "PickupObject(Potato)", "PutObject(Banana2)"])).node == 1.0


def test_node_with_no_objects_is_zero(domain):
    assert r(domain, answer([])).node == 0.0
    assert r(domain, answer(["Fly(Banana)", "take the potato"])).node == 0.0


def test_node_accepts_env_objects_as_json_text(domain):
    plan = answer(["PickupObject(Apple)", "PutObject(Apple, Sofa)"])
    assert r(domain, plan, env=json.dumps(ENV)).node == r(domain, plan).node == 0.5


# ---------------------------------------------------------------- R_edge

@pytest.mark.parametrize(("plan", "edge"), [
    (GT, 1.0),
    (["GotoLocation(CounterTop)", "PickupObject(Potato)", "HeatObject(Potato)", "PutObject(Potato, CounterTop)"],
     1.0),
    (["PickupObject(Potato)", "PickupObject(Apple)"], 0.0),  # A -> A is no edge (the hand is full)
    (["PickupObject(Potato)", "PickupObject(Potato)"], 0.0),  # duplicated step
    (["GotoLocation(Fridge)", "GotoLocation(Fridge)"], 0.0),  # forbidden in the domain
    (["PickupObject(Potato)", "Fly(Kitchen)", "PutObject(Potato, CounterTop)"], 0.0),  # unknown subtask
    (["PickupObject(Potato)", "PutObject(Potato)"], 0.0),  # missing argument: not a node
    (["PickupObject(Potato, CounterTop)"], 0.0),  # one argument too many
    (["PickupObject(Potato)", "take it to the counter"], 0.0),  # unparsable item
    (["PutObject(Potato, CounterTop)"], 1.0),  # one node: the empty product
    (["Fly(Kitchen)"], 0.0),
    ([], 0.0),
])
def test_edge_reward(domain, plan, edge):
    assert r(domain, answer(plan)).edge == edge


def test_edge_reads_list_and_object_steps(domain):
    plan = [["PickupObject", "Potato"], {"action": "PutObject", "args": ["Potato", "CounterTop"]}]
    got = r(domain, answer(plan), critical=["PickupObject(Potato)", "PutObject(Potato, CounterTop)"])
    assert (got.edge, got.node, got.inst) == (1.0, 1.0, 0.5)
    assert r(domain, answer([["PickupObject", 3], "PutObject(Potato, CounterTop)"])).edge == 0.0


def test_graph_reward_holds_for_a_path_the_gt_does_not_take(domain):
    """The task graph admits other feasible paths: a valid detour keeps R_node and R_edge at 1."""
    plan = ["PickupObject(Potato)", "GotoLocation(Microwave)", "HeatObject(Potato)", "PutObject(Potato, CounterTop)"]
    assert r(domain, answer(plan)) == Rewards(1.0, 1.0, 1.0, 0.5)


# ---------------------------------------------------------------- R_inst

@pytest.mark.parametrize(("plan", "inst"), [
    (GT, 1.0),
    (["PickupObject(Potato)", "HeatObject(Potato)", "PutObject(Potato, CounterTop)"], 1.0),  # default filled
    (["GotoLocation(Cabinet)", *GT], 0.5),  # covers the critical steps, differs from GT
    (["PickupObject(Potato)", "HeatObject(Potato, Fridge)", "PutObject(Potato, CounterTop)"], 0.5),  # `_`
    (["PickupObject(Potato)", "PutObject(Potato, CounterTop)"], 0.0),  # heating missing
    (["PickupObject(Potato)", "HeatObject(Potato)", "PutObject(Potato, Cabinet)"], 0.0),  # wrong place
    (["HeatObject(Potato)", "PickupObject(Potato)", "PutObject(Potato, CounterTop)"], 0.5),  # order: not GT
    ([*GT, *GT], 0.5),  # duplicated plan
    ([], 0.0),
])
def test_instruction_reward_two_stage(domain, plan, inst):
    assert r(domain, answer(plan)).inst == inst


def test_critical_step_written_as_non_node_does_not_count(domain):
    plan = ["PickupObject(Potato)", "HeatObject(Potato, Microwave, Now)", "PutObject(Potato, CounterTop)"]
    assert r(domain, answer(plan)).inst == 0.0


def test_critical_steps_derived_from_the_task_type_when_the_column_is_absent(domain):
    for plan, inst in [(GT, 1.0), (["GotoLocation(Cabinet)", *GT], 0.5),
                       (["PickupObject(Potato)", "HeatObject(Potato, Fridge)", "PutObject(Potato, CounterTop)"], 0.5),
                       (["PickupObject(Potato)", "PutObject(Potato, CounterTop)"], 0.0)]:
        assert r(domain, answer(plan), critical=None).inst == inst


def test_no_known_critical_steps_leaves_only_the_exact_match(domain):
    assert r(domain, answer(["GotoLocation(Cabinet)", *GT]), critical=[]).inst == 0.0
    assert r(domain, answer(["GotoLocation(Cabinet)", *GT]), critical=None, task_type=None).inst == 0.0
    assert r(domain, answer(GT), critical=[]).inst == 1.0


def test_critical_omitted_argument_is_a_wildcard(domain):
    plan = answer(["PickupObject(Potato)", "HeatObject(Potato, Fridge)", "PutObject(Potato, Cabinet)"])
    assert r(domain, plan, critical=["HeatObject(Potato)", "PutObject(Potato)"]).inst == 0.5
    assert r(domain, plan, critical=["HeatObject(Potato)", "PutObject(Potato, CounterTop)"]).inst == 0.0


@pytest.mark.parametrize(("mode", "exact", "covered", "neither"), [
    ("two_stage", 1.0, 0.5, 0.0),
    ("critical_only", 1.0, 1.0, 0.0),
    ("gt_only", 1.0, 0.0, 0.0),
])
def test_instruction_reward_ablation_modes(domain, mode, exact, covered, neither):
    assert r(domain, answer(GT), mode=mode).inst == exact
    assert r(domain, answer(["GotoLocation(Cabinet)", *GT]), mode=mode).inst == covered
    assert r(domain, answer(GT[:1]), mode=mode).inst == neither


def test_unknown_inst_mode_is_rejected(domain):
    with pytest.raises(ValueError, match="R_inst mode"):
        RewardScorer(domain, inst_mode="exactish")


# ---------------------------------------------------------------- size and totals

def test_100kb_outputs_are_capped_like_the_plan_contract(domain):
    long_think = "x" * 100_000
    # the closing tags lie past the 20,000-character cap: nothing is read
    assert r(domain, answer(GT, think=long_think)) == Rewards(0.0, 0.0, 0.0, 0.0)
    # a complete answer first, then 100 kB of chatter: the plan is read, the XML shape fails
    assert r(domain, answer(GT) + " blah" * 20_000) == Rewards(0.0, 1.0, 1.0, 1.0)
    # 100 kB of steps inside a valid shape: cut, so the JSON is broken
    huge = answer(["PickupObject(Potato)", "PutObject(Potato, CounterTop)"] * 2_000)
    assert len(huge) > 100_000
    assert r(domain, huge) == Rewards(0.0, 0.0, 0.0, 0.0)


def test_long_plans_within_the_cap_are_scored_exactly(domain):
    plan = ["PickupObject(Potato)", "PutObject(Potato, CounterTop)"] * 300  # ~18 kB, every pair an edge
    got = r(domain, answer(plan, think=""))
    assert got == Rewards(1.0, 1.0, 1.0, 0.0)


def test_total_is_the_sum(domain):
    got = r(domain, answer(["PickupObject(Potato)", "HeatObject(Potato)", "PutObject(Potato, Banana)"]))
    assert got == Rewards(1.0, pytest.approx(3 / 4), 1.0, 0.0)
    assert got.total == pytest.approx(1 + 3 / 4 + 1 + 0)


# ---------------------------------------------------------------- R_inst mode `goal`

SLICE_ENV = {"obj": ["ButterKnife", "Knife", "Tomato", "TomatoSliced"], "rec": ["CounterTop", "DiningTable",
             "SinkBasin"], "mov": [], "spec": ["SinkBasin"]}
SLICE_GT = ["PickupObject(ButterKnife)", "SliceObject(Tomato, ButterKnife)", "PutObject(ButterKnife, SinkBasin)",
            "PickupObject(TomatoSliced)", "PutObject(TomatoSliced, DiningTable)"]
SLICE_CRIT = ["PutObject(TomatoSliced, DiningTable)"]
SLICE_GOAL = [{"predicate": "in", "args": ["TomatoSliced", "DiningTable"], "count": 1, "positive": True}]


@pytest.mark.parametrize(("plan", "two_stage", "goal"), [
    (SLICE_GT, 1.0, 1.0),
    # another knife, put down elsewhere: as right as the GT plan
    (["PickupObject(Knife)", "SliceObject(Tomato, Knife)", "PutObject(Knife, CounterTop)",
      "PickupObject(TomatoSliced)", "PutObject(TomatoSliced, DiningTable)"], 0.5, 1.0),
    # covers the critical step without slicing first: the slice does not exist, the goal is not reached
    (["PickupObject(TomatoSliced)", "PutObject(TomatoSliced, DiningTable)"], 0.5, 0.5),
    (["PickupObject(Tomato)", "PutObject(Tomato, DiningTable)"], 0.0, 0.0),
])
def test_goal_mode_counts_a_plan_that_reaches_the_goal_as_the_exact_match(domain, plan, two_stage, goal):
    for mode, inst in (("two_stage", two_stage), ("goal", goal)):
        got = score(domain, answer(plan), SLICE_ENV, SLICE_GT, SLICE_CRIT, "composed", mode, goal=SLICE_GOAL)
        assert got.inst == inst, mode


def test_goal_mode_without_a_goal_is_the_two_stage_reward(domain):
    other = ["GotoLocation(Cabinet)", *GT]
    assert r(domain, answer(other), mode="goal").inst == r(domain, answer(other)).inst == 0.5
    assert r(domain, answer(GT), mode="goal").inst == 1.0
