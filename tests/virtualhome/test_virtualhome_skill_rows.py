"""`graphthink dataset skill`: rows for the task types a domain adds to virtualhome.gt (examples/new_skill's
get_dressed), each plan using the new skill, reaching its goal in the semantics and in the simulator; held-out
classes never bound; a domain adding nothing is refused in one line."""

from __future__ import annotations

import json
from itertools import islice
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DRESS = ROOT / "examples" / "new_skill" / "virtualhome_dress.gt"


@pytest.fixture(scope="module")
def dress():
    from graphthink.domain import load_domain

    return load_domain(DRESS)


@pytest.fixture(scope="module")
def rows(dress, vh):
    from graphthink.datasets.skill_rows import new_task_types, skill_rows

    return list(islice(skill_rows(dress, str(DRESS), new_task_types(dress, vh), hold_out=["clothes_hat", "shoes"]), 4))


def test_rows_use_the_new_skill_and_reach_its_goal(dress, rows):
    from graphthink.simulate import simulate

    assert len(rows) == 4
    for row in rows:
        assert row.task_type == "get_dressed"
        assert row.gt_plan[-1].startswith("Dress(") and row.critical == [row.gt_plan[-1]]
        assert [g["predicate"] for g in row.goal] == ["wearing"]
        garment = row.task_args["c"]
        assert garment in row.env_objects["clothes"]
        assert garment.replace("_", " ") in row.instruction
        assert simulate(dress, row.env_objects, row.plan_steps(), row.goal_atoms(), extra=row.initial_atoms()).success


def test_rows_execute_in_the_simulator_and_dress_the_character(dress, rows):
    from graphthink.datasets.skill_rows import NO_GOAL
    from graphthink.envs.virtualhome.resources import load_graphs
    from graphthink.envs.virtualhome.runner import run_plan

    for row in rows:
        graph = load_graphs(row.id.rsplit("-", 1)[1])["init_graph"]
        run = run_plan(dress, row.plan_steps(), graph, NO_GOAL)
        assert run.executable and any(line.startswith("[PUTON]") for line in run.script)


def test_held_out_classes_are_never_bound(rows):
    assert not {r.task_args["c"] for r in rows} & {"clothes_hat", "shoes"}


def test_a_domain_adding_no_task_type_is_refused(vh):
    from graphthink.datasets.skill_rows import SkillError, new_task_types

    with pytest.raises(SkillError, match="declares no task type beyond"):
        new_task_types(vh, vh)


def test_cli_writes_rows_and_refuses_a_missing_domain(tmp_path, capsys):
    from graphthink.cli import main

    out = tmp_path / "dress.jsonl"
    assert main(["dataset", "skill", "--domain", str(DRESS), "--n", "2", "--out", str(out)]) == 0
    written = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(written) == 2 and all(r["gt_plan"][-1].startswith("Dress(") for r in written)
    capsys.readouterr()
    assert main(["dataset", "skill", "--out", str(tmp_path / "none.jsonl")]) == 2
    err = capsys.readouterr().err
    assert "needs --domain" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "none.jsonl").exists()
    assert main(["dataset", "skill", "--domain", str(ROOT / "domains" / "virtualhome.gt"),
                 "--out", str(tmp_path / "base.jsonl")]) == 2
    assert "declares no task type beyond" in capsys.readouterr().err
    assert not (tmp_path / "base.jsonl").exists()


def test_a_hold_out_no_task_binds_is_refused(tmp_path, capsys):
    from graphthink.cli import main

    out = tmp_path / "typo.jsonl"
    assert main(["dataset", "skill", "--domain", str(DRESS), "--hold-out", "headst", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--hold-out headst: not an object class" in err and "headset" in err
    assert not out.exists()
