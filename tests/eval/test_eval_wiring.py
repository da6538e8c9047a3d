"""`graphthink eval` wiring: closed-loop ablations on ALFRED rows and the VirtualHome evaluation."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from graphthink.ablations import ABLATIONS
from graphthink.datasets import generate, spec_for, write_rows


def _eval(*argv: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "graphthink.cli", "eval", "--quiet", *argv],
                          capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    path = tmp_path_factory.mktemp("eval_wiring") / "valid_unseen.jsonl"
    write_rows(path, generate(spec_for("valid_unseen"), n=4, seed=0, progress=False))
    return path


def test_eval_ablations_report(dataset, tmp_path):
    out = tmp_path / "report"
    r = _eval("--dataset", str(dataset), "--planner", "oracle", "--ablation", "full,no_replan", "--report", str(out))
    assert r.returncode == 0, r.stderr
    res = json.loads((out / "results.json").read_text())
    assert res["planners"]["oracle"]["summary"]["sr"] == 1.0  # planner-level metrics untouched
    ab = res["ablations"]
    assert ab["replanner"] == "rule"
    by_ab = ab["planners"]["oracle"]
    assert list(by_ab) == ["full", "no_replan"]
    for name, a in by_ab.items():
        s, tasks = a["summary"], a["tasks"]
        assert s["n"] == len(tasks) == 4
        assert 0.0 <= s["sr"] <= 1.0 and 0.0 <= s["gc"] <= 1.0
        assert s["sr"] == sum(t["success"] for t in tasks) / 4
        assert s["replans"] == sum(t["replans"] for t in tasks) / 4
        if name == "no_replan":
            assert s["replans"] == 0.0
    # replanning only adds: the full loop does at least as well as the loop without it, and it replans
    assert by_ab["full"]["summary"]["sr"] >= by_ab["no_replan"]["summary"]["sr"]
    assert by_ab["full"]["summary"]["gc"] >= by_ab["no_replan"]["summary"]["gc"]
    assert by_ab["full"]["summary"]["sr"] == 1.0  # oracle plans + the full loop: every task succeeds
    md = (out / "report.md").read_text()
    assert "| oracle | full | 4 |" in md and "| oracle | no_replan | 4 |" in md


@pytest.mark.parametrize(("argv", "needle"), [
    (("--ablation", "full,nope"), "unknown ablation 'nope'"),
    (("--replanner", "llm"), "give --ablation too"),
    (("--rerank", "3"), "--rerank is for --env virtualhome"),
])
def test_eval_ablation_bad_input(dataset, tmp_path, argv, needle):
    r = _eval("--dataset", str(dataset), *argv, "--report", str(tmp_path / "x"))
    assert r.returncode == 2 and needle in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "x").exists()


def test_eval_ablation_choices_cover_loop_configs():
    r = subprocess.run([sys.executable, "-m", "graphthink.cli", "eval", "--help"], capture_output=True, text=True)
    assert all(name in r.stdout for name in ABLATIONS)


def test_eval_virtualhome_oracle(tmp_path):
    out = tmp_path / "vh"
    r = _eval("--env", "virtualhome", "--planner", "oracle", "--limit", "5", "--report", str(out))
    assert r.returncode == 0, r.stderr
    res = json.loads((out / "results.json").read_text())
    s = res["oracle"]["summary"]
    assert s["tasks"] == 5 and len(res["oracle"]["judgements"]) == 5
    assert s["success"] > 90.0
    assert "| oracle | 5 |" in (out / "summary.md").read_text()


@pytest.mark.parametrize(("argv", "needle"), [
    (("--ablation", "full"), "--ablation is not supported with --env virtualhome"),
    (("--planner", "search"), "unknown planner for --env virtualhome 'search'"),
    (("--domain", "domains/alfred.gt"), "no VirtualHome translation"),
    (("--planner", "llm", "--rerank", "-1"), "--rerank -1: must be 0 (off) to 50"),
    (("--planner", "llm", "--threads", "0"), "--threads 0: must be at least 1"),
])
def test_eval_virtualhome_bad_input(tmp_path, argv, needle):
    r = _eval("--env", "virtualhome", *argv, "--report", str(tmp_path / "x"))
    assert r.returncode == 2 and needle in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "x").exists()
