"""Hostile input to `graphthink plan/run/eval/dataset/train/serve` (every case fails before a model is loaded,
so they run in-process): exit code, one clear line, no traceback, nothing outside the output touched."""

from __future__ import annotations

import json
import socket
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
from hostile_helpers import assert_clear, changed, snapshot, spawn

OBJ = "Potato,DiningTable,Microwave,CounterTop"


def write(name: str, data: str | bytes) -> Callable[[Path], None]:
    def setup(root: Path) -> None:
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_bytes(data if isinstance(data, bytes) else data.encode("utf-8"))
    return setup


def nothing(root: Path) -> None:
    return None


@dataclass(frozen=True)
class Case:
    id: str
    argv: tuple[str, ...]
    code: int
    fragment: str
    setup: Callable[[Path], None] = nothing
    outputs: tuple[str, ...] = ()


def row(**changes) -> str:
    """A dataset row (valid unless changed) as one JSONL line."""
    base = {"id": "t1", "domain": "domains/alfred.gt", "task_type": "pick_and_place_simple",
            "floor_plan": "FloorPlan1", "seed": 0, "instruction": "Put an apple on the counter top.",
            "env_objects": {"obj": ["Apple"], "rec": ["CounterTop"]}, "gt_plan": ["PickupObject(Apple)",
            "PutObject(Apple, CounterTop)"], "critical": [], "goal": [{"predicate": "in", "args": ["Apple",
            "CounterTop"], "count": 1, "positive": True}], "horizon": 2, "task_args": {"o": "Apple", "r": "CounterTop"}}
    base.update(changes)
    return json.dumps(base) + "\n"


BAD_GOAL_ARITY = row(goal=[{"predicate": "in", "args": ["Apple"], "count": 1, "positive": True}])
BAD_GOAL_COUNT = row(goal=[{"predicate": "in", "args": ["Apple", "CounterTop"], "count": -3, "positive": True}])
OBJECTS_JSON = {"obj": ["Unicorn"], "rec": ["DiningTable"]}

CASES = [
    # plan
    Case("plan-empty-instruction", ("plan", "--instruction", " ", "--objects", OBJ), 2, "--instruction must be 1 to"),
    Case("plan-100kb-instruction", ("plan", "--instruction", "x" * 100_000, "--objects", OBJ), 2, "2,000 characters"),
    Case("plan-max-iterations-0", ("plan", "--instruction", "hi", "--objects", OBJ, "--max-iterations", "0"), 2,
         "--max-iterations must be at least 1"),
    Case("plan-max-new-tokens-0", ("plan", "--instruction", "hi", "--objects", OBJ, "--max-new-tokens", "0"), 2,
         "--max-new-tokens must be 1 to"),
    Case("plan-threads-0", ("plan", "--instruction", "hi", "--objects", OBJ, "--threads", "0"), 2,
         "--threads must be 1 to"),
    Case("plan-unknown-object", ("plan", "--instruction", "hi", "--objects", "Potato,Unicorn"), 1,
         "unknown object type(s) 'Unicorn'"),
    Case("plan-json-unknown-type", ("plan", "--instruction", "hi", "--objects", "o.json"), 1,
         "'Unicorn' in 'obj'", write("o.json", json.dumps(OBJECTS_JSON))),
    Case("plan-json-unknown-class", ("plan", "--instruction", "hi", "--objects", "o.json"), 1,
         "unknown meta-class(es) 'fruit'", write("o.json", '{"fruit": ["Apple"]}')),
    Case("plan-json-invalid", ("plan", "--instruction", "hi", "--objects", "o.json"), 1, "o.json:1:2: invalid JSON",
         write("o.json", "{oops")),
    Case("plan-json-binary", ("plan", "--instruction", "hi", "--objects", "o.json"), 1, "o.json: not UTF-8",
         write("o.json", b"\xff\xfe\xfa")),
    Case("plan-json-wrong-shape", ("plan", "--instruction", "hi", "--objects", "o.json"), 1, "expected a list",
         write("o.json", "42")),
    Case("plan-missing-domain", ("plan", "--domain", "nope.gt", "--instruction", "hi", "--objects", OBJ), 1,
         "domain not found: nope.gt"),
    Case("plan-bad-strategy", ("plan", "--instruction", "hi", "--objects", OBJ, "--strategy", "magic"), 2,
         "invalid choice"),
    Case("plan-bad-backend", ("plan", "--instruction", "hi", "--objects", OBJ, "--backend", "ftp://x"), 1,
         "unknown backend 'ftp://x'"),
    # run
    Case("run-domain-without-alfred", ("run", "--domain", "examples/first_domain/tea.gt", "--task", "x"), 2,
         "no 'translate alfred' block"),
    Case("run-unknown-task", ("run", "--task", "nope"), 1, "no task 'nope'"),
    Case("run-negative-replans", ("run", "--task", "x", "--max-replans", "-1"), 2, "--max-replans must be >= 0"),
    Case("run-long-instruction", ("run", "--instruction", "y" * 5000), 2, "2,000 characters"),
    Case("run-binary-dataset", ("run", "--task", "t1", "--dataset", "d.jsonl"), 1, "d.jsonl:1: not UTF-8",
         write("d.jsonl", b"\x89PNG\r\n\x1a\n\x00\x00")),
    Case("run-missing-dataset", ("run", "--task", "t1", "--dataset", "gone.jsonl"), 1, "gone.jsonl: no such dataset"),
    Case("run-task-and-instruction", ("run", "--task", "a", "--instruction", "b"), 2, "not allowed with"),
    # eval
    Case("eval-n-0", ("eval", "--dataset", "d.jsonl", "--n", "0", "--report", "r"), 2, "--n 0: must be at least 1",
         write("d.jsonl", row())),
    Case("eval-missing-dataset", ("eval", "--dataset", "gone.jsonl", "--report", "r"), 1, "no such dataset"),
    Case("eval-binary-dataset", ("eval", "--dataset", "d.jsonl", "--report", "r"), 1, "d.jsonl:1: not UTF-8",
         write("d.jsonl", b"\x00\xff\xfe")),
    Case("eval-empty-dataset", ("eval", "--dataset", "d.jsonl", "--report", "r"), 2, "holds no tasks",
         write("d.jsonl", "\n\n")),
    Case("eval-bad-json-row", ("eval", "--dataset", "d.jsonl", "--report", "r"), 1, "d.jsonl:2:",
         write("d.jsonl", row() + "{not json\n")),
    Case("eval-goal-wrong-arity", ("eval", "--dataset", "d.jsonl", "--report", "r"), 1,
         "has 1 argument(s); 'in' takes 2", write("d.jsonl", BAD_GOAL_ARITY)),
    Case("eval-goal-negative-count", ("eval", "--dataset", "d.jsonl", "--report", "r"), 1, "count",
         write("d.jsonl", BAD_GOAL_COUNT)),
    Case("eval-unknown-plan-step", ("eval", "--dataset", "d.jsonl", "--report", "r"), 1,
         "'Fly(Apple)' is not a subtask", write("d.jsonl", row(gt_plan=["Fly(Apple)"]))),
    Case("eval-report-is-user-dir", ("eval", "--dataset", "d.jsonl", "--report", "domains"), 2,
         "is not an eval report", write("d.jsonl", row())),
    Case("eval-report-is-user-file", ("eval", "--dataset", "d.jsonl", "--report", "notes.txt"), 2,
         "exists and is not a directory", write("d.jsonl", row())),
    Case("eval-unknown-planner", ("eval", "--dataset", "d.jsonl", "--planner", "wizard", "--report", "r"), 2,
         "unknown planner 'wizard'", write("d.jsonl", row())),
    Case("eval-unknown-ablation", ("eval", "--dataset", "d.jsonl", "--ablation", "nope", "--report", "r"), 2,
         "unknown ablation 'nope'", write("d.jsonl", row())),
    Case("eval-vh-with-dataset", ("eval", "--env", "virtualhome", "--dataset", "d.jsonl", "--report", "r"), 2,
         "--dataset is not used with --env virtualhome"),
    Case("eval-replanner-without-ablation", ("eval", "--dataset", "d.jsonl", "--replanner", "llm", "--report", "r"),
         2, "give --ablation too"),
    # dataset
    Case("dataset-split-not-alfred", ("dataset", "long", "--split", "train", "--out", "x.jsonl"), 2,
         "--split applies to 'alfred' only"),
    Case("dataset-n-0", ("dataset", "alfred", "--n", "0", "--out", "x.jsonl"), 2, "--n 0: must be at least 1"),
    Case("dataset-out-directory", ("dataset", "alfred", "--n", "1", "--out", "domains"), 2, "is a directory"),
    Case("dataset-bad-kind", ("dataset", "mars", "--out", "x.jsonl"), 2, "invalid choice"),
    Case("dataset-composed-option-elsewhere", ("dataset", "alfred", "--chain", "0.5", "--out", "x.jsonl"), 2,
         "--chain does not apply to 'alfred'; drop it"),
    Case("dataset-tools-virtualhome", ("dataset", "virtualhome", "--tools", "first", "--out", "x.jsonl"), 2,
         "--tools does not apply to 'virtualhome'; drop it"),
    # train
    Case("train-missing-config", ("train", "--dataset", "d.jsonl", "--config", "nope.yaml", "--output", "o"), 1,
         "config not found: nope.yaml"),
    Case("train-bad-yaml", ("train", "--dataset", "d.jsonl", "--config", "c.yaml", "--output", "o"), 1,
         "c.yaml:2:1: invalid YAML", write("c.yaml", "a: [\n")),
    Case("train-unknown-ablation", ("train", "--dataset", "d.jsonl", "--config", "c.yaml", "--output", "o",
                                    "--ablation", "nope"), 1, "nope", write("c.yaml", "{}\n")),
    # serve (argument checks before the model loads)
    Case("serve-bad-port", ("serve", "--port", "70000"), 2, "--port 70000: must be 0 to 65535"),
    Case("serve-max-batch-0", ("serve", "--max-batch", "0"), 2, "--max-batch 0: must be 1 to 64"),
    Case("serve-body-timeout-0", ("serve", "--body-timeout", "0"), 2, "--body-timeout 0"),
]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_graphthink_hostile(case: Case, work: Path, gt):
    case.setup(work)
    before = snapshot(work)
    run = gt(*case.argv)
    assert_clear(run, case.code, case.fragment)
    assert changed(before, snapshot(work), case.outputs) == []


def test_serve_port_in_use(work: Path, gt):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        run = gt("serve", "--port", str(s.getsockname()[1]))
    assert_clear(run, 2, "cannot listen on 127.0.0.1")


@pytest.fixture(scope="module")
def small_dataset(tmp_path_factory) -> Path:
    from graphthink.datasets import generate, spec_for
    from graphthink.datasets.rows import write_rows

    path = tmp_path_factory.mktemp("data") / "d.jsonl"
    write_rows(path, generate(spec_for("valid_unseen"), n=2, seed=0, progress=False))
    return path


def test_eval_replaces_its_own_report_only(work: Path, gt, small_dataset: Path):
    argv = ("eval", "--dataset", str(small_dataset), "--planner", "oracle", "--report", "r", "--quiet")
    assert_clear(gt(*argv), 0, "report: r/report.md")
    assert sorted(p.name for p in (work / "r").iterdir()) == ["horizon.png", "report.md", "results.json"]
    assert (work / "r").stat().st_mode & 0o777 == 0o777 & ~_umask()  # not mkdtemp's 0700
    assert_clear(gt(*argv), 0, "report: r/report.md")  # an earlier report is replaced
    (work / "r" / "notes.txt").write_text("mine", encoding="utf-8")
    before = snapshot(work)
    assert_clear(gt(*argv), 2, "is not an eval report")
    assert changed(before, snapshot(work)) == []
    assert not [p for p in work.iterdir() if p.name.startswith(".r.")]


def test_dataset_file_mode_and_no_temp_left(work: Path, gt):
    assert_clear(gt("dataset", "alfred", "--n", "1", "--quiet", "--out", "x.jsonl"), 0, "wrote 1 tasks")
    assert (work / "x.jsonl").stat().st_mode & 0o777 == 0o666 & ~_umask()
    assert not [p for p in work.iterdir() if p.name.startswith(".x.jsonl")]


def _umask() -> int:
    import os

    mask = os.umask(0)
    os.umask(mask)
    return mask


@pytest.mark.parametrize("argv,code,fragment", [
    (["plan", "--instruction", "z" * 100_000, "--objects", OBJ], 2, "2,000 characters"),
    (["eval", "--dataset", "d.jsonl", "--n", "0", "--report", "r"], 2, "--n 0"),
    (["run", "--domain", "examples/first_domain/tea.gt", "--task", "x"], 2, "no 'translate alfred' block"),
])
def test_real_process_exit_codes(work: Path, argv, code, fragment):
    (work / "d.jsonl").write_text(row(), encoding="utf-8")
    before = snapshot(work)
    assert_clear(spawn("graphthink.cli", argv, work, timeout=300), code, fragment)
    assert changed(before, snapshot(work)) == []
