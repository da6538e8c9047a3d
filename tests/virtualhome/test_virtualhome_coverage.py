"""Issue 14: the abstraction covers every test program, the planner sees only what a user has, more train rows."""

from __future__ import annotations

import json
import os
from itertools import islice

import pytest

from graphthink.datasets.virtualhome import load_tasks, split
from graphthink.envs.virtualhome.abstract import abstract_program
from graphthink.envs.virtualhome.runner import run_plan
from graphthink.eval.judge import judge
from graphthink.plan import Step

# Test tasks whose GT plan reaches the goal only at class level, and why (the table of docs/virtualhome.md).
INSTANCE_EXCEPTIONS = {
    "149_1": "the annotated goal holds phone 1000; the scene has other phones and the instruction does not say which",
    "431_1": "the annotated goal holds phone 1000; the scene has other phones and the instruction does not say which",
}


@pytest.fixture(scope="module")
def tasks():
    return {t.id: t for t in load_tasks()}


def test_puton_has_a_subtask(vh, tasks):
    ab = abstract_program(["[WALK] <headset> (1000)", "[GRAB] <headset> (1000)", "[PUTON] <headset> (1000)"])
    assert [s.text() for s in ab.steps] == ["PickUp(headset)", "PutOn(headset)"] and ab.dropped == ()
    task = tasks["415_1"]  # Listen to music: the headset goes on (ON(headset, character))
    j = judge(vh, task, task.plan_steps())
    assert j.success and "[PUTON] <headset> (1000)" in j.script


def test_a_repeated_pickup_takes_the_same_cup_and_a_repeated_delivery_another_plate(vh, tasks):
    drink = tasks["26_1"]  # PickUp(cup); ...; Put(cup, sink); PickUp(cup); ...; Drink(cup)
    j = judge(vh, drink, drink.plan_steps())
    grabs = [line for line in j.script if line.startswith("[GRAB] <cup>")]
    assert len(grabs) == 2 and len(set(grabs)) == 1 and j.success
    dishes = tasks["383_1"]  # Put(plate, dishwasher) twice: two plates
    j = judge(vh, dishes, dishes.plan_steps())
    assert len({line for line in j.script if line.startswith("[GRAB] <plate>")}) == 2 and j.success


def test_a_repeated_observing_step_keeps_its_instance_and_a_repeated_switch_takes_another(vh, tasks):
    email = tasks["407_1"]  # the trained planner's plan: Type and LookAt twice, the scene has two of each
    plan = ["Walk(home_office)", "Sit(chair)", "SwitchOn(computer)", "Type(keyboard)", "LookAt(computer)",
            "LookAt(computer)", "Type(keyboard)"]
    j = judge(vh, email, [Step.parse(s) for s in plan])
    assert j.executable and j.success, (j.error, j.message)
    assert len({line for line in j.script if line.startswith("[TYPE]")}) == 1
    assert len({line for line in j.script if line.startswith("[LOOKAT]")}) == 1
    j = judge(vh, email, [Step.parse("SwitchOn(light)"), Step.parse("SwitchOn(light)")])  # the lights are on
    assert len({line for line in j.script if line.startswith("[WALK] <light>")}) == 2


def test_a_switch_takes_an_instance_it_changes_and_plugs_in_an_unplugged_one(vh, tasks):
    light = tasks["616_1"]  # the home office's light is on; the bathroom's (64) is the one that is off
    j = judge(vh, light, [Step.parse("Walk(home_office)"), Step.parse("SwitchOn(light)")])
    assert "[SWITCHON] <light> (64)" in j.script and j.success, (j.script, j.unmet)
    tv = tasks["134_1"]  # television 410 is unplugged: it is plugged in first
    j = judge(vh, tv, [Step.parse("Walk(home_office)"), Step.parse("SwitchOn(television)")])
    plug, switch = j.script.index("[PLUGIN] <television> (410)"), j.script.index("[SWITCHON] <television> (410)")
    assert plug < switch and j.additional_steps == 0
    no_plug = tasks["729_2"]  # computer 417 is PLUGGED_OUT but has no plug: nothing to plug in, nothing fails
    j = judge(vh, no_plug, [Step.parse("Walk(computer)"), Step.parse("SwitchOn(computer)")])
    assert j.executable and not any(line.startswith("[PLUGIN]") for line in j.script)
    work = tasks["440_1"]  # seated in the office: the office's computer (on), not the bedroom's (off)
    j = judge(vh, work, [Step.parse(s) for s in ("Walk(home_office)", "Sit(chair)", "SwitchOn(computer)")])
    assert j.executable and "[SIT] <chair> (356)" in j.script, (j.error, j.message)


def test_a_grab_from_a_closed_container_opens_it_first(vh, tasks):
    novel = tasks["617_2"]  # novel 1000 lies in the closed nightstand 100: the agent is close to both after the walk
    j = judge(vh, novel, [Step.parse(s) for s in ("Walk(bedroom)", "PickUp(novel)", "Read(novel)")])
    assert j.success and j.additional_steps == 0, (j.script, j.error, j.message)
    assert j.script.index("[OPEN] <nightstand> (100)") < j.script.index("[GRAB] <novel> (1000)")
    glass = tasks["286_2"]  # the plan opens the freezer, but the glass it grounds to is in the closed cupboard 229
    j = judge(vh, glass, [Step.parse(s) for s in ("Walk(dining_room)", "PickUp(water_glass)", "Drink(water_glass)")])
    assert j.executable and "[OPEN] <cupboard> (229)" in j.script, (j.script, j.error, j.message)
    free = tasks["963_2"]  # a phone out in the open: nothing to open
    j = judge(vh, free, [Step.parse(s) for s in ("Walk(phone)", "PickUp(phone)")])
    assert j.executable and not any(line.startswith("[OPEN]") for line in j.script)


def test_a_seated_agent_grabs_what_it_holds_again_rather_than_reach_across_the_room(vh, tasks):
    book = tasks["628_1"]  # the novel is in hand; the other novels are out of reach of the couch
    plan = [Step.parse(s) for s in ("Walk(home_office)", "PickUp(novel)", "Sit(couch)", "PickUp(novel)",
                                    "Read(novel)")]
    j = judge(vh, book, plan)
    # the repeated grab is an additional step (counted, not executed): one novel was grabbed, and it was read
    assert j.success and j.additional_steps == 1, (j.script, j.error, j.message)
    assert len([line for line in j.script if line.startswith("[GRAB] <novel>")]) == 1, j.script
    # standing, a second PickUp still takes another instance (two hands)
    j = judge(vh, book, [Step.parse(s) for s in ("Walk(home_office)", "PickUp(novel)", "PickUp(novel)")])
    assert len({line for line in j.script if line.startswith("[GRAB] <novel>")}) == 2, (j.script, j.message)


def test_every_test_task_gt_plan_abstracts_and_executes(vh):
    _, test = split(load_tasks())
    assert len(test) == 105
    failed = {}
    for t in test:
        j = judge(vh, t, t.plan_steps())
        assert j.executable and j.class_success, (t.id, j.error, j.message, j.unmet)
        if not j.success:
            failed[t.id] = j.unmet
    assert set(failed) == set(INSTANCE_EXCEPTIONS), failed


# Test tasks whose GT plan state-aware decoding cannot write, and why: the step is an error in the simulator too.
DECODING_EXCEPTIONS = {
    "509_2": "walks while lying (the simulator refuses: stand up first)",
    "806_1": "walks while sitting (the simulator refuses: stand up first)",
    "98_1": "walks while sitting (the simulator refuses: stand up first)",
    "446_2": "two Puts of a plate after two PickUps: a type-level delete takes both plates out of the hands",
}


def test_state_aware_decoding_admits_the_test_tasks_gt_plans(vh):
    """The constraint never takes the right plan away: each GT step is among the steps state-aware decoding
    allows after the GT steps before it (the planner's view: the scene, the agent's own posture and hands)."""
    from graphthink.envs.virtualhome.evaluate import planner_view
    from graphthink.planner.constraint import StateAwareSteps

    _, test = split(load_tasks())
    refused = {}
    for t in test:
        env, initial = planner_view(vh, t)
        allowed = StateAwareSteps(vh, env, initial)
        plan = tuple(t.gt_plan)
        first = next((i for i in range(len(plan)) if plan[i] not in allowed(plan[:i])), None)
        if first is not None:
            refused[t.id] = plan[:first + 1]
    assert set(refused) == set(DECODING_EXCEPTIONS), refused


def test_an_agent_seated_at_the_start_may_stand_up_first(vh, tasks):
    from graphthink.envs.virtualhome.evaluate import planner_view

    _, initial = planner_view(vh, tasks["158_1"])  # the character sits on the couch in the initial graph
    assert ("sitting",) in initial and ("resting",) in initial


def test_class_level_goal_allows_another_instance_of_the_same_class(vh, tasks):
    task = tasks["149_1"]
    run = run_plan(vh, task.plan_steps(), task.init_graph(), task.goal_spec())
    assert not run.success and run.class_success and run.unmet == ("HOLDS_RH(65, 1000)",)


@pytest.mark.parametrize("strategy", ["compact", "compact_rag"])
def test_planner_input_holds_no_goal_gt_program_or_gt_objects(vh, tasks, strategy):
    """The planner sees the task's name + description and the scene (and, retrieving, solved train tasks):
    changing every GT field (goal, program, GT plan, the program's objects) changes nothing it is given, and
    grounding does not use them either."""
    from graphthink.eval.virtualhome import llm_plan_fn
    from graphthink.planner.backends import ScriptedBackend

    task = tasks["27_2"]
    train = [t for t in split(list(tasks.values()))[0] if t.id != task.id]  # the task unseen, as a test task is
    blind = task.model_copy(update={"goal": {"goal": [], "actions": []}, "program": (), "gt_plan": (),
                                    "dropped": (), "objects": {}})
    seen = []
    for t in (task, blind):
        backend = ScriptedBackend(['<answer>{"high_level": ["PickUp(soap)"]}</answer>'])
        steps, _ = llm_plan_fn(vh, train, backend, strategy, constrained=False, verify=False)(t)
        seen.append((backend.prompts, [s.text() for s in steps]))
    assert seen[0] == seen[1]
    prompt = json.dumps(seen[0][0])
    assert task.instruction.split(".")[0] in prompt
    assert ("Similar solved tasks" in prompt) == (strategy == "compact_rag")
    assert "1001" not in prompt and "1003" not in prompt  # no instance id of the program or the goal
    assert not any(line in prompt for line in task.program) and "washing_machine" in prompt  # the scene's
    plan = [Step("PickUp", ("clothes_jacket",)), Step("Put", ("clothes_jacket", "washing_machine"))]
    assert judge(vh, task, plan) == judge(vh, task.model_copy(update={"objects": {}}), plan)


def test_derived_goal_matches_the_annotation(tasks):
    from graphthink.datasets.virtualhome_rows import derive_goal

    task = tasks["27_2"]
    derived = derive_goal(task.program, task.init_graph())
    edges = {(g["from_id"], g["relation_type"], g["to_id"]) for g in derived["goal"] if "relation_type" in g}
    assert {(1003, "ON", 1001), (1002, "ON", 1001)} <= edges
    assert {"id": 1001, "class_name": "washing_machine", "state": "ON"} in derived["goal"]
    assert derive_goal(["[GRAB] <soap> (1002)"], task.init_graph()) is None  # does not execute


def test_a_derived_goal_is_the_same_whatever_the_hash_seed():
    """The simulator's edges follow its sets' order, which PYTHONHASHSEED changes; a derived goal (and so the
    dataset file) does not: two processes with different seeds write it alike."""
    import subprocess
    import sys

    code = ("import json; from graphthink.datasets.virtualhome_rows import derive_goal; "
            "from graphthink.envs.virtualhome.resources import load_graphs, load_program; "
            "print(json.dumps(derive_goal(load_program('1040_2')[2], load_graphs('1040_2')['init_graph'])))")
    out = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                          env={**os.environ, "PYTHONHASHSEED": seed}).stdout for seed in ("1", "2")]
    assert out[0] == out[1] and json.loads(out[0])["goal"]


def test_virtualhome_rows_are_dataset_rows_and_train_rows(vh, tmp_path):
    from graphthink.datasets.rows import read_rows, write_rows
    from graphthink.datasets.virtualhome_rows import rows
    from graphthink.training.data import load_rows

    path = tmp_path / "vh.jsonl"
    write_rows(path, islice(rows(vh, "domains/virtualhome.gt", "train"), 3))
    read = read_rows(path)
    assert len(read) == 3 and len(load_rows(path)) == 3
    row = read[0]
    assert row.gt_plan and row.goal and row.horizon == len(row.gt_plan) and set(row.critical) <= set(row.gt_plan)
    assert all(Step.parse(s).action in vh.subtask_by_name for s in row.gt_plan)
    assert {"room", "thing"} <= set(row.env_objects) and "wall" not in row.env_objects["thing"]
    _, test = split(load_tasks())
    assert not {r.id.split("-")[3] for r in read} & {t.id for t in test}


def test_cross_domain_rows_are_in_the_layers_subtasks_and_reach_the_goal(vh, alf_vh):
    """`graphthink dataset virtualhome --domain domains/alfred_virtualhome.gt`: the train side in ALFRED's
    subtasks (the cross-domain row with VirtualHome data); each kept plan reaches its goal in the simulator."""
    from graphthink.datasets.virtualhome_rows import cross_domain_rows

    tasks = {t.id: t for t in load_tasks()}
    got = list(islice(cross_domain_rows(vh, alf_vh, "domains/alfred_virtualhome.gt"), 3))
    assert len(got) == 3 and all(r.domain == "domains/alfred_virtualhome.gt" for r in got)
    for row in got:
        steps = [Step.parse(s) for s in row.gt_plan]
        assert all(s.action in alf_vh.subtask_by_name for s in steps)
        task = tasks[row.id.split("-")[3]]
        run = run_plan(alf_vh, steps, task.init_graph(), task.goal_spec())
        assert run.success or run.class_success
        assert set(row.env_objects) <= set(alf_vh.metaclass_by_name)  # the scene in the layer's meta-classes
