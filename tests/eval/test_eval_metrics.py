"""Evaluation: the oracle succeeds everywhere; corrupted plans fail with the right error category."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from graphthink.datasets import generate, spec_for, write_rows
from graphthink.datasets.affordances import alfred_affordances
from graphthink.domain import REPO_ROOT, load_domain
from graphthink.eval import evaluate, judge, make_planner, results, write_report
from graphthink.plan import Step


@pytest.fixture(scope="module")
def long_rows():
    return list(generate(spec_for("long"), 17, seed=2, progress=False))


@pytest.fixture(scope="module")
def domain():
    return load_domain(REPO_ROOT / "domains" / "alfred_long.gt")


def _judge(domain, row, steps):
    return judge(domain, row, steps, affords=alfred_affordances().allowed)


def test_oracle_is_perfect(domain, long_rows):
    items = evaluate(domain, long_rows, make_planner("oracle", domain), progress=False)
    assert all(j.success and j.sr and j.gc == 1.0 and j.graph_ok and j.gt_match for j in items)
    assert all(j.msr == j.asr == j.wtr == j.aer == 0.0 for j in items)


def test_dropped_step_is_a_missing_step(domain, long_rows):
    for row in long_rows:
        steps = row.plan_steps()
        k = next(i for i, s in enumerate(steps) if s.action in ("HeatObject", "CoolObject", "CleanObject",
                                                                   "PutObject"))
        j = _judge(domain, row, steps[:k] + steps[k + 1:])
        assert not j.success and not j.sr and j.msr > 0, (row.id, j)


def test_swapped_steps_are_a_wrong_transfer(domain, long_rows):
    for row in long_rows:
        steps = row.plan_steps()
        k = next(i for i in range(len(steps) - 1) if steps[i].action != steps[i + 1].action)
        swapped = [*steps[:k], steps[k + 1], steps[k], *steps[k + 2:]]
        j = _judge(domain, row, swapped)
        assert not j.success and j.wtr > 0, (row.id, swapped, j)


def test_wrong_object_is_an_affordance_error(domain, long_rows):
    aff = alfred_affordances()
    done = 0
    for row in long_rows:
        steps = row.plan_steps()
        for k, s in enumerate(steps):
            if s.action not in ("HeatObject", "CoolObject", "CleanObject"):
                continue
            wrong = next((o for o in row.env_objects["obj"] if not aff.allowed(Step(s.action, (o, *s.args[1:])))),
                         None)
            if wrong is None:
                continue
            bad = [*steps[:k], Step(s.action, (wrong, *s.args[1:])), *steps[k + 1:]]
            j = _judge(domain, row, bad)
            assert not j.success and j.aer > 0, (row.id, bad, j)
            done += 1
            break
    assert done >= 5


def test_alternative_plan_judged_by_execution(domain, long_rows):
    """A graph-valid plan that differs from the GT (the knife put down elsewhere) is judged in the world."""
    tried = 0
    for row in long_rows:
        steps = row.plan_steps()
        k = next((i for i, s in enumerate(steps) if s.action == "PutObject" and s.args[0] == "Knife"), None)
        if k is None or "DiningTable" not in row.env_objects["rec"] or "DiningTable" in row.task_args.values():
            continue
        alt = [*steps[:k], Step("PutObject", ("Knife", "DiningTable")), *steps[k + 1:]]
        j = _judge(domain, row, alt)
        assert j.graph_ok and not j.gt_match and j.judged_by == "execution" and j.success == j.sr
        tried += 1
    assert tried >= 1


def test_empty_plan(domain, long_rows):
    j = _judge(domain, long_rows[0], [])
    assert not j.graph_ok and not j.success and j.msr == 1.0 and j.gc < 1.0


def test_report_files_and_cli(tmp_path, long_rows):
    data = tmp_path / "long.jsonl"
    write_rows(data, long_rows[:6])
    out = tmp_path / "rep"
    cmd = [sys.executable, "-m", "graphthink.cli", "eval", "--dataset", str(data), "--planner", "oracle,search",
           "--beam", "2", "--report", str(out), "--quiet"]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    assert sorted(p.name for p in out.iterdir()) == ["horizon.png", "report.md", "results.json"]
    r = json.loads((out / "results.json").read_text())
    assert r["planners"]["oracle"]["summary"]["accuracy"] == 1.0
    assert set(r["planners"]) == {"oracle", "search-beam2"}
    assert all(7 <= int(h) <= 12 for h in r["planners"]["oracle"]["by_horizon"])
    assert "| subtasks |" in (out / "report.md").read_text()
    bad = subprocess.run([*cmd[:6], "--planner", "nope", "--report", str(tmp_path / "x")], capture_output=True,
                         text=True, timeout=300)
    assert bad.returncode != 0 and "unknown planner 'nope'" in bad.stderr and "Traceback" not in bad.stderr
    assert not (tmp_path / "x").exists()
    (tmp_path / "broken.jsonl").write_text("{oops\n")
    bad = subprocess.run([*cmd[:4], "--dataset", str(tmp_path / "broken.jsonl"), "--report", str(tmp_path / "x")],
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode != 0 and "broken.jsonl:1:" in bad.stderr and "Traceback" not in bad.stderr


def test_write_report_replaces_atomically(tmp_path, domain, long_rows):
    items = evaluate(domain, long_rows[:2], make_planner("oracle", domain), progress=False)
    out = tmp_path / "r"
    write_report(out, results({"oracle": items}, {"dataset": "x"}))
    write_report(out, results({"oracle": items[:1]}, {"dataset": "y"}))
    assert json.loads((out / "results.json").read_text())["meta"]["dataset"] == "y"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


def test_llm_planner_plugs_in(domain, long_rows):
    """graphthink.planner.Planner satisfies the harness's Planner protocol (scripted backend, no model)."""
    from graphthink.eval.planners import Planner as PlannerProtocol
    from graphthink.plan import format_answer
    from graphthink.planner import Planner, ScriptedBackend

    rows = long_rows[:2]
    answers = [format_answer(r.plan_steps()) for r in rows]
    planner = Planner(domain, ScriptedBackend(answers))
    assert isinstance(planner, PlannerProtocol)
    items = evaluate(domain, rows, planner, progress=False)
    assert [j.success for j in items] == [True, True] and all(j.gt_match for j in items)
