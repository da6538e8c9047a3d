"""The closed loop in the ALFRED world: replanning fixes what only the world reveals; every run is bounded."""

from __future__ import annotations

import json

import pytest

from graphthink.cli import main
from graphthink.domain import load_domain
from graphthink.loop import ABLATIONS, LoopConfig, ablation, run_episode
from graphthink.memory.vocab import Vocabulary
from graphthink.planner.backends import ScriptedBackend
from graphthink.replanning.backends import ReplanGenerator
from graphthink.replanning.mismatch import mismatch_tasks
from graphthink.replanning.replanner import Replanner


@pytest.fixture(scope="module")
def domain():
    return load_domain()


@pytest.fixture(scope="module")
def vocab(domain):
    return Vocabulary(domain)


@pytest.fixture(scope="module")
def tasks():
    return {e.category: e for e in mismatch_tasks(1)}


def run(domain, vocab, episode, name="full"):
    return run_episode(domain, vocab, episode, Replanner(domain), ablation(name))


def test_generated_set_has_every_category(tasks):
    assert set(tasks) == {"hidden", "absent", "misaligned", "noise"}
    hidden = tasks["hidden"]
    assert hidden.plan[0].action == "PickupObject"


def test_closed_container_replan_succeeds_where_open_loop_fails(domain, vocab, tasks):
    ep = tasks["hidden"]
    full = run(domain, vocab, ep)
    assert full.success and full.replans >= 1
    first = full.subtasks[0]
    assert not first.ok and first.event["kind"] == "not_found"
    assert first.decision["verdict"] == "revise" and first.decision["plan"][0].startswith("OpenObject(")
    assert any(c.startswith("add (") and ", in, " in c for s in full.subtasks for c in s.scene_changes)
    open_loop = run(domain, vocab, ep, "no_replan")
    assert not open_loop.success and "no low-level replanning" in open_loop.reason
    assert not run(domain, vocab, ep, "no_replan_low").success


def test_absent_receptacle_is_replaced(domain, vocab, tasks):
    ep = tasks["absent"]
    assert run(domain, vocab, ep).success
    assert run(domain, vocab, ep, "no_replan_high").success  # the low-level error trigger fixes it too
    assert not run(domain, vocab, ep, "no_replan").success


def test_misaligned_receptacle_needs_the_subtask_checkpoint(domain, vocab, tasks):
    ep = tasks["misaligned"]
    full = run(domain, vocab, ep)
    assert full.success and any(s.decision and s.decision["trigger"]["kind"] == "subtask_done"
                                and s.decision["verdict"] == "revise" for s in full.subtasks)
    assert not run(domain, vocab, ep, "no_replan_high").success


def test_garbage_revisions_still_terminate_with_a_reason(domain, vocab, tasks):
    garbage = ReplanGenerator(ScriptedBackend(['REVISE <answer>{"high_level": ["Dance(Apple)", 7]}</answer> ' * 3]))
    for ep in tasks.values():
        cfg = LoopConfig(max_subtasks=12)
        tr = run_episode(domain, vocab, ep, Replanner(domain, garbage, max_replans=1000), cfg)
        assert tr.reason and len(tr.subtasks) <= 12
        assert all(s.decision["source"] != "scripted" for s in tr.subtasks if s.decision)


def test_valid_but_endless_revisions_hit_the_subtask_bound(domain, vocab, tasks):
    def answer(messages):
        steps = ("CloseObject(Fridge)", "OpenObject(Fridge)")
        if "Current subtask: OpenObject" not in messages[-1]["content"]:
            steps = steps[::-1]
        return "REVISE <think></think><answer>" + json.dumps({"high_level": list(steps)}) + "</answer>"

    ep = tasks["hidden"]
    tr = run_episode(domain, vocab, ep, Replanner(domain, ReplanGenerator(ScriptedBackend(answer)), max_replans=1000),
                     LoopConfig(max_subtasks=9))
    assert len(tr.subtasks) == 9 and not tr.success
    assert tr.reason.startswith("gave up: 9 subtasks executed")
    assert tr.replans >= 5


def test_replan_budget_gives_up_with_reason(domain, vocab, tasks):
    tr = run_episode(domain, vocab, tasks["hidden"], Replanner(domain, max_replans=0), ABLATIONS["full"])
    assert not tr.success and "budget" in tr.reason


def test_run_command_writes_trace_atomically(tmp_path, tasks, capsys):
    out = tmp_path / "t" / "trace.json"
    assert main(["run", "--task", tasks["hidden"].id, "--trace", str(out), "--quiet"]) == 0
    data = json.loads(out.read_text())
    assert data["success"] and data["replans"] >= 1 and data["subtasks"][0]["event"]["kind"] == "not_found"
    assert [p.name for p in out.parent.iterdir()] == ["trace.json"]
    assert "SUCCESS" in capsys.readouterr().out


def test_run_command_bad_task_is_one_line_error(tmp_path, capsys):
    out = tmp_path / "trace.json"
    assert main(["run", "--task", "hidden-NoSuchPlan", "--trace", str(out)]) != 0
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "no task 'hidden-NoSuchPlan'" in err
    assert not out.exists()


def test_dataset_row_runs_under_each_ablation(domain, vocab, tasks):
    from graphthink.datasets.rows import Row
    from graphthink.envs.alfred import AlfredWorld
    from graphthink.replanning.episodes import closed_loop_row

    ep = tasks["hidden"]
    env = AlfredWorld.from_floor_plan(ep.floor_plan, ep.seed).env_objects(domain)
    row = Row(id="r1", domain="domains/alfred.gt", task_type=ep.task_type, floor_plan=ep.floor_plan, seed=ep.seed,
              instruction=ep.instruction, env_objects=env, gt_plan=[s.text() for s in ep.plan], critical=[], goal=[],
              horizon=len(ep.plan), task_args=dict(ep.task_args))
    outcomes = {name: closed_loop_row(domain, row, ablation=name, vocab=vocab).success for name in ABLATIONS}
    assert outcomes["full"] and outcomes["no_replan_high"] and outcomes["no_memory"]
    assert not outcomes["no_replan"] and not outcomes["no_replan_low"]
