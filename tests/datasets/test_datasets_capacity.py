"""Generators refuse tasks already done in the initial world, stop at once when `--n` exceeds what exists,
and clean up on SIGTERM as on Ctrl-C."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import time

import pytest

from graphthink.datasets import generate, spec_for
from graphthink.datasets.generators import CapacityError, Stats, capacity
from graphthink.domain import REPO_ROOT, load_domain
from graphthink.envs.alfred import AlfredWorld

CLI = [sys.executable, "-m", "graphthink.cli", "dataset", "alfred", "--split", "valid_unseen", "--quiet"]


def test_no_row_is_done_before_it_starts():
    stats = Stats()
    rows = list(generate(spec_for("valid_unseen"), 70, seed=0, progress=False, stats=stats))
    domain = load_domain(REPO_ROOT / "domains" / "alfred.gt")
    for r in rows:
        world = AlfredWorld.from_floor_plan(r.floor_plan, r.seed)
        assert not world.check_goal(domain.task_by_name[r.task_type], r.task_args).success, r.id
    assert stats.rejected.get("goal holds initially", 0) > 0  # such candidates exist and were refused


def test_capacity_counts_distinct_tasks():
    spec = spec_for("valid_unseen")
    cap = capacity(spec, 10_000)
    assert set(cap) == set(spec.task_types) and all(c > 0 for c in cap.values())
    assert capacity(spec, 5) == dict.fromkeys(spec.task_types, 5)  # counting stops at the limit
    with pytest.raises(CapacityError, match=r"--n 3000 is more than the \d+ distinct tasks possible"):
        next(generate(spec, 3000, progress=False))


def test_cli_n_beyond_capacity_fails_fast(tmp_path):
    out = tmp_path / "x.jsonl"
    t0 = time.monotonic()
    res = subprocess.run([*CLI, "--n", "3000", "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert time.monotonic() - t0 < 300  # about 1.5 s on an idle machine; this bounds a hang, not the speed
    assert res.returncode == 1 and "Traceback" not in res.stderr
    m = re.search(r"more than the (\d+) distinct tasks possible", res.stderr)
    assert m and 0 < int(m.group(1)) < 3000, res.stderr
    assert list(tmp_path.iterdir()) == []


VH_CLI = [sys.executable, "-m", "graphthink.cli", "dataset", "virtualhome", "--quiet"]


@pytest.mark.parametrize("cli", [[*CLI, "--n", "800"], VH_CLI], ids=["alfred", "virtualhome"])
def test_cli_sigterm_leaves_nothing_behind(tmp_path, cli):
    out = tmp_path / "x.jsonl"
    proc = subprocess.Popen([*cli, "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not any(tmp_path.iterdir()) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    assert proc.poll() is None, "finished before it could be interrupted"
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err, (proc.returncode, err[-3000:])
    assert list(tmp_path.iterdir()) == []


def test_sigterm_noted_mid_write_stops_at_the_next_row(tmp_path, monkeypatch):
    from graphthink.commands import dataset as command

    monkeypatch.setattr(command, "_TERMINATED", type(command._TERMINATED)())
    written = []

    def rows():
        for row in generate(spec_for("valid_unseen"), 5, seed=0, progress=False):
            written.append(row.id)
            if len(written) == 2:  # the handler runs here, between two rows
                command._note_terminate(signal.SIGTERM, None)
            yield row

    assert command._write(str(tmp_path / "x.jsonl"), rows()) is None
    assert len(written) == 2 and list(tmp_path.iterdir()) == []
