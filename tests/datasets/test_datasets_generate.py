"""Dataset generators: schema, determinism, splits, feasibility; every GT plan succeeds in the world."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from graphthink.datasets import generate, read_rows, spec_for, split_floor_plans, write_rows
from graphthink.datasets.rows import DatasetError
from graphthink.datasets.world_check import run_in_semantics, run_in_world
from graphthink.domain import REPO_ROOT, load_domain
from graphthink.envs.alfred import classes
from graphthink.search import graph_valid


@pytest.fixture(scope="module")
def sets():
    return {name: list(generate(spec_for(name), n, seed=1, progress=False))
            for name, n in (("train", 14), ("valid_unseen", 14), ("long", 17), ("novel", 10))}


def test_splits_follow_alfred():
    train, unseen = set(split_floor_plans("train")), set(split_floor_plans("valid_unseen"))
    assert not train & unseen
    assert split_floor_plans("valid_seen") == split_floor_plans("train")
    assert {int(f[len("FloorPlan"):]) for f in unseen} == set(classes().test_scenes)


def test_rows_schema_and_round_robin(sets):
    for name, rows in sets.items():
        spec = spec_for(name)
        assert [r.task_type for r in rows[: len(spec.task_types)]] == list(spec.task_types)[: len(rows)]
        for r in rows:
            assert r.horizon == len(r.gt_plan) and r.instruction and r.goal and r.critical
            assert r.floor_plan in spec.floor_plans
            assert all("_" not in c for c in r.critical)  # wildcards filled from the GT plan


def test_unseen_scenes_absent_from_train(sets):
    assert {r.floor_plan for r in sets["valid_unseen"]}.isdisjoint(split_floor_plans("train"))


def test_long_horizon_range_and_types(sets):
    long = sets["long"]
    assert len({r.task_type for r in long}) == 17
    assert all(7 <= r.horizon <= 12 for r in long)


def test_oracle_plans_succeed_in_world_and_graph(sets):
    for name, rows in sets.items():
        for r in rows:
            domain = load_domain(REPO_ROOT / r.domain)
            steps = r.plan_steps()
            assert graph_valid(domain, steps) and steps[0].action in domain.start_subtasks
            assert run_in_semantics(domain, r.env_objects, steps, r.goal_atoms()).success
            check = run_in_world(domain, r.floor_plan, r.seed, steps, domain.task_by_name[r.task_type], r.task_args)
            if name == "novel" and not check.supported:
                continue  # the world lacks AI2-THOR's new actions: checked in the semantics above
            assert check.supported and check.success, (r.id, check.message)


def test_deterministic_for_a_seed():
    a = [r.model_dump() for r in generate(spec_for("valid_seen"), 7, seed=3, progress=False)]
    b = [r.model_dump() for r in generate(spec_for("valid_seen"), 7, seed=3, progress=False)]
    c = [r.model_dump() for r in generate(spec_for("valid_seen"), 7, seed=4, progress=False)]
    assert a == b and a != c


def test_sliced_variants_and_articles(sets):
    rows = list(generate(spec_for("train"), 70, seed=2, progress=False))
    sliced = [r for r in rows if any(v.endswith("Sliced") for v in r.task_args.values())]
    assert sliced and all("slice" in r.instruction for r in sliced)
    assert all(r.gt_plan[1].startswith("SliceObject(") for r in sliced)
    assert not any(" a apple" in r.instruction.lower() or " an potato" in r.instruction.lower() for r in rows)


def test_jsonl_roundtrip_and_bad_file(tmp_path, sets):
    path = tmp_path / "d.jsonl"
    assert write_rows(path, sets["train"]) == len(sets["train"])
    assert read_rows(path) == sets["train"]
    bad = tmp_path / "bad.jsonl"
    bad.write_text(path.read_text().splitlines()[0] + "\n{not json\n")
    with pytest.raises(DatasetError, match=r"bad.jsonl:2:2: expected one JSON object per line .*found '\{not json'"):
        read_rows(bad)
    row = json.loads(path.read_text().splitlines()[0])
    del row["gt_plan"]
    bad.write_text(json.dumps(row) + "\n")
    with pytest.raises(DatasetError, match=r"bad.jsonl:1: gt_plan"):
        read_rows(bad)


def test_cli_writes_atomically(tmp_path):
    out = tmp_path / "sub" / "v.jsonl"
    cmd = [sys.executable, "-m", "graphthink.cli", "dataset", "alfred", "--split", "valid_unseen", "--n", "3",
           "--seed", "5", "--out", str(out), "--quiet"]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert len(read_rows(out)) == 3
    assert [p.name for p in out.parent.iterdir()] == ["v.jsonl"]  # no temporary left behind
    zero = [*cmd[:-7], "--n", "0", "--out", str(tmp_path / "zero.jsonl")]
    res = subprocess.run(zero, capture_output=True, text=True, timeout=300)
    assert res.returncode != 0 and "--n 0: must be at least 1" in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "zero.jsonl").exists()
