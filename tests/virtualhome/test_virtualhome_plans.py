"""Grounding plans into VirtualHome scripts, abstraction of programs, the task set and GT checks."""

from __future__ import annotations

from pathlib import Path

import pytest

from graphthink.datasets.virtualhome import load_tasks, split, subsample
from graphthink.envs.virtualhome.abstract import abstract_program
from graphthink.envs.virtualhome.evaluate import run_program
from graphthink.envs.virtualhome.grounding import Grounder, GroundingError, expand
from graphthink.envs.virtualhome.resources import load_graphs
from graphthink.envs.virtualhome.runner import run_plan
from graphthink.envs.virtualhome.scene import scene_view
from graphthink.eval.judge import judge, summarize
from graphthink.plan import Step

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def laundry():
    return next(t for t in load_tasks(["Wash clothes"]) if t.id == "27_2")


def test_translation_writes_virtualhome_syntax(vh, laundry):
    g = Grounder(laundry.init_graph())
    lines = [ln.text() for ln in expand(vh, Step("Put", ("clothes_jacket", "washing_machine")), 0, g)]
    assert lines == ["[WALK] <washing_machine> (1001)", "[PUTBACK] <clothes_jacket> (1003) <washing_machine> (1001)"]


def test_cross_domain_names_map_to_virtualhome_classes(alf_vh, laundry):
    g = Grounder(laundry.init_graph())
    lines = [ln.text() for ln in expand(alf_vh, Step("PutObject", ("SoapBar", "CounterTop")), 0, g)]
    assert lines[0].startswith("[WALK] <kitchen_counter> (") and lines[1].startswith("[PUTBACK] <soap> (")


def test_grounding_errors(vh, laundry):
    g = Grounder(laundry.init_graph())
    with pytest.raises(GroundingError) as err:
        expand(vh, Step("PickUp", ("unicorn",)), 0, g)
    assert err.value.category == "hallucination"
    with pytest.raises(GroundingError) as err:
        expand(vh, Step("Put", ("soap",)), 0, g)
    assert err.value.category == "argument_count"


def test_plan_runs_in_simulator_and_reaches_goal(vh, laundry):
    plan = [Step("Open", ("washing_machine",)), Step("PickUp", ("soap",)), Step("Put", ("soap", "washing_machine")),
            Step("PickUp", ("clothes_jacket",)), Step("Put", ("clothes_jacket", "washing_machine")),
            Step("Close", ("washing_machine",)), Step("SwitchOn", ("washing_machine",))]
    run = run_plan(vh, plan, laundry.init_graph(), laundry.goal_spec())
    assert run.success and run.executable, run
    assert "[SWITCHON] <washing_machine> (1001)" in run.script
    incomplete = run_plan(vh, plan[:-1], laundry.init_graph(), laundry.goal_spec())
    assert not incomplete.success and incomplete.executable and "ON(washing_machine.1001)" in incomplete.unmet
    wrong = run_plan(vh, [Step("Put", ("soap", "washing_machine"))], laundry.init_graph(), laundry.goal_spec())
    assert wrong.error == "missing_step" and wrong.failed_step == 0


def test_abstraction_of_a_program():
    ab = abstract_program(["[WALK] <dining_room> (201)", "[WALK] <soap> (1002)", "[FIND] <soap> (1002)",
                           "[GRAB] <soap> (1002)", "[WALK] <sink> (5)", "[PUTBACK] <soap> (1002) <sink> (5)",
                           "[PUSH] <sink> (5)", "[TURNTO] <television> (7)", "[WATCH] <television> (7)"])
    # consecutive moves count once, moves the next subtask makes anyway vanish, TURNTO before WATCH too
    assert [s.text() for s in ab.steps] == ["PickUp(soap)", "Put(soap, sink)", "Watch(television)"]
    seated = abstract_program(["[WALK] <bedroom> (3)", "[SIT] <bed> (4)", "[WALK] <bed> (4)"])
    assert [s.text() for s in seated.steps] == ["Walk(bedroom)", "Sit(bed)", "Walk(bed)"]
    assert ab.dropped == ("PUSH",) and ab.objects["soap"] == (1002,)


def test_task_set_and_split():
    tasks = load_tasks()
    assert len(tasks) == 342 and len({t.family for t in tasks}) == 26
    train, test = split(tasks)
    assert not {t.id for t in train} & {t.id for t in test} and len(train) + len(test) == 342
    assert {t.family for t in test} == {t.family for t in tasks if sum(x.family == t.family for x in tasks) > 1}
    assert split(tasks) == (train, test)
    sample = subsample(test, 25)  # 25 families have test tasks ("Get some water" has one program: train)
    assert len({t.family for t in sample}) == len(sample) == len({t.family for t in test})


def test_scene_view_in_both_domains(vh, alf_vh, laundry):
    view = scene_view(vh, laundry.init_graph(), laundry.object_ids(), laundry.goal_spec())
    assert view.env_objects["clothes"] == ["clothes_jacket"] and not view.inexpressible
    assert {g.text() for g in view.goal} >= {"is_on(washing_machine)", "on(clothes_jacket, washing_machine)"}
    cross = scene_view(alf_vh, laundry.init_graph(), laundry.object_ids(), laundry.goal_spec())
    assert "SoapBar" in cross.env_objects["obj"] and cross.env_objects["washer"] == ["washing_machine"]
    assert "in(clothes_jacket, washing_machine)" in {g.text() for g in cross.goal}


def test_gt_program_and_gt_plan_of_each_sampled_family(vh):
    tasks = subsample(load_tasks(), 4, seed=3)
    programs = [run_program(t) for t in tasks]
    assert all(j.success for j in programs), [j for j in programs if not j.success]
    plans = [judge(vh, t, t.plan_steps()) for t in tasks]
    assert summarize(plans)["tasks"] == 4
    assert sum(j.success for j in plans) >= 3
    assert load_graphs(tasks[0].id)["init_graph"] == tasks[0].init_graph()


def test_cli_writes_the_split_and_rejects_bad_domains(tmp_path, capsys):
    from graphthink.envs.virtualhome.__main__ import main

    assert main(["tasks", "--out", str(tmp_path)]) == 0
    train = (tmp_path / "train.jsonl").read_text().splitlines()
    test = (tmp_path / "test.jsonl").read_text().splitlines()
    assert (len(train), len(test)) == (237, 105)
    from graphthink.planner import load_examples

    examples = load_examples(tmp_path / "train.jsonl")  # the planner reads the rows as examples
    assert len(examples) == 237 and examples[0].steps and all(isinstance(v, list) for v in examples[0].objects.values())
    assert main(["eval", "--domain", str(tmp_path / "missing.gt"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "domain not found" in err


def test_a_missing_precondition_the_simulator_cannot_name_is_an_error_not_a_crash(vh):
    """virtualhome-eval's TemporalOrderChecker indexes the missing preconditions; picking the remote up while
    seated on the couch (task 684_2) fails with none listed, which crashed the evaluation."""
    task = next(t for t in load_tasks() if t.id == "684_2")
    plan = [Step.parse(s) for s in ("Walk(home_office)", "Sit(couch)", "PickUp(remote_control)",
                                    "SwitchOn(television)", "Watch(television)")]
    j = judge(vh, task, plan)
    assert not j.success and j.error  # judged, with its error category
