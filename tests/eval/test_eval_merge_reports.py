"""bench/merge_reports.py: reports over disjoint slices merge into the report of the whole set, closed-loop
ablations included, and reports that do not fit together are refused."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

from graphthink.datasets import generate, spec_for, write_rows

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def merge_reports():
    spec = importlib.util.spec_from_file_location("bench_merge_reports", ROOT / "bench" / "merge_reports.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _eval(rows, path: Path, report: Path, *argv: str) -> Path:
    write_rows(path, rows)
    r = subprocess.run([sys.executable, "-m", "graphthink.cli", "eval", "--quiet", "--dataset", str(path),
                        "--planner", "oracle", "--report", str(report), *argv],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return report


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("merge_reports")
    rows = list(generate(spec_for("valid_unseen"), n=5, seed=3, progress=False))
    loop = ("--ablation", "full,no_replan,no_memory")
    return {"whole": _eval(rows, tmp / "all.jsonl", tmp / "whole", *loop),
            "a": _eval(rows[:2], tmp / "a.jsonl", tmp / "a", *loop),
            "b": _eval(rows[2:], tmp / "b.jsonl", tmp / "b", *loop),
            "plain": _eval(rows[2:], tmp / "b.jsonl", tmp / "plain")}


def test_slices_merge_into_the_whole_sets_report(merge_reports, reports, tmp_path):
    assert merge_reports.main([str(tmp_path / "merged"), str(reports["a"]), str(reports["b"])]) == 0
    merged = json.loads((tmp_path / "merged" / "results.json").read_text())
    whole = json.loads((reports["whole"] / "results.json").read_text())
    assert merged["ablations"] == whole["ablations"]  # every loop run and summary, decisions included
    assert [t["id"] for t in merged["planners"]["oracle"]["tasks"]] == \
        [t["id"] for t in whole["planners"]["oracle"]["tasks"]]
    assert merged["meta"]["tasks"] == 5 and (tmp_path / "merged" / "report.md").is_file()


@pytest.mark.parametrize(("pair", "needle"), [
    (("a", "plain"), "no closed-loop ablations, expected closed-loop ablations"),
    (("a", "a"), "the reports share tasks"),
])
def test_reports_that_do_not_fit_are_refused(merge_reports, reports, tmp_path, capsys, pair, needle):
    out = tmp_path / "merged"
    assert merge_reports.main([str(out), *(str(reports[p]) for p in pair)]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1 and not out.exists()


def test_compare_runs_reads_closed_loop_runs_task_by_task(reports, capsys):
    spec = importlib.util.spec_from_file_location("bench_compare_runs", ROOT / "bench" / "compare_runs.py")
    compare_runs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(compare_runs)
    assert compare_runs.main([str(reports["whole"]), str(reports["b"]), "--ablation", "no_memory"]) == 0
    assert "no_memory, 3 shared tasks" in capsys.readouterr().out
    whole = compare_runs.loop_tasks(reports["whole"], None, "no_replan")
    full = compare_runs.loop_tasks(reports["whole"], None, "full")
    c = compare_runs.compare_loops(whole, full)
    assert c["tasks"] == 5 and c["lost"] == [] and compare_runs.compare_loops(full, full)["same"] == 5
    assert compare_runs.main([str(reports["whole"]), str(reports["plain"]), "--ablation", "full"]) == 2
    assert "plain: no closed-loop runs" in capsys.readouterr().err
    assert compare_runs.main([str(reports["whole"]), str(reports["a"]), "--ablation", "no_replan_low"]) == 2
    assert "no closed-loop run 'no_replan_low'" in capsys.readouterr().err


def test_loop_rule_beside_reruns_a_reports_loops_on_its_plans(reports, capsys):
    spec = importlib.util.spec_from_file_location("bench_loop_rule_beside", ROOT / "bench" / "loop_rule_beside.py")
    beside = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(beside)
    assert beside.main([str(reports["whole"])]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [ln.split()[1] for ln in lines] == ["full", "no_replan", "no_memory"]
    assert all("won 0 lost 0; outcomes equal 5/5" in ln for ln in lines)  # the report's loops are rule ones
    assert beside.main([str(reports["plain"])]) == 2
    assert "expected closed-loop runs of one planner, found []" in capsys.readouterr().err
