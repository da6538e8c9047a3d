"""The shipped planner (bundled base + models/graphthink-alfred-135m): constrained decoding keeps its plans,
batched decoding equals one-by-one decoding, state-aware plans are executable, and the demo succeeds."""

from __future__ import annotations

import subprocess
import sys

import pytest

from graphthink.models import PLANNER_DIR
from graphthink.planner.verify import Level

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not (PLANNER_DIR / "adapter_config.json").is_file(),
                                 reason="the trained planner is not in models/ (scripts/train_planner.sh)")]


@pytest.fixture(scope="module")
def planner_setup(alfred_domain):
    from graphthink.datasets import generate, spec_for
    from graphthink.planner import TransformersBackend

    rows = list(generate(spec_for("valid_unseen"), n=7, seed=3, progress=False))
    return alfred_domain, TransformersBackend(), rows


def _planner(domain, backend, mode: str):
    from graphthink.planner import Planner

    return Planner(domain, backend, strategy="compact", constrained=mode != "free", state_aware=mode == "state",
                   verify=False)


def test_constrained_decoding_keeps_a_valid_unconstrained_plan(planner_setup):
    domain, backend, rows = planner_setup
    checked = 0
    for row in rows:
        free = _planner(domain, backend, "free").plan(row.instruction, row.env_objects)
        if not free.valid:
            continue
        checked += 1
        for mode in ("graph", "state"):
            constrained = _planner(domain, backend, mode).plan(row.instruction, row.env_objects)
            assert [s.text() for s in constrained.plan] == [s.text() for s in free.plan], (mode, row.instruction)
    assert checked >= 4  # the trained model plans most of these rows validly on its own


def test_batched_decoding_equals_one_by_one(planner_setup):
    domain, backend, rows = planner_setup
    planner = _planner(domain, backend, "state")
    tasks = [(r.instruction, r.env_objects) for r in rows[:4]]
    batched = planner.plan_many(tasks, batch_size=4)
    single = [planner.plan(*t) for t in tasks]
    assert [[s.text() for s in b.plan] for b in batched] == [[s.text() for s in s1.plan] for s1 in single]
    assert all(b.first.verification.ok(Level.STATE) for b in batched)  # executable by construction


def test_demo_succeeds():
    proc = subprocess.run([sys.executable, "-m", "graphthink.cli", "demo"], capture_output=True, text=True,
                          timeout=900)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "SUCCESS" in proc.stdout


def test_drafted_jump_forward_writes_the_model_own_plan_in_fewer_passes(planner_setup):
    domain, backend, rows = planner_setup
    planner = _planner(domain, backend, "state")
    outputs, passes = {}, {}
    for jump in (True, False):
        backend.jump_forward = jump
        backend.last_stats.clear()
        outputs[jump] = [planner.plan(r.instruction, r.env_objects).raw for r in rows[:4]]
        passes[jump] = sum(s.forward_passes for s in backend.last_stats)
    backend.jump_forward = True
    assert outputs[True] == outputs[False]
    assert passes[True] * 2 < passes[False], passes
    engine = backend.engine
    backend.use_engine(None)  # transformers' own forward: its cache crops a rejected draft the same way
    try:
        assert [planner.plan(r.instruction, r.env_objects).raw for r in rows[:2]] == outputs[True][:2]
    finally:
        backend.use_engine(engine)


def test_verify_keeps_only_what_the_model_would_write(planner_setup):
    import torch

    _, backend, _ = planner_setup
    logits = torch.full((8,), -1e9)
    logits[3] = 0.0
    assert backend._verify(logits.clone(), 3, 0.0) == 3 and backend._verify(logits.clone(), 5, 0.0) == 3
    assert {backend._verify(logits.clone(), 5, 1.0) for _ in range(20)} == {3}  # sampled: never a zero-p draft
    assert {backend._verify(logits.clone(), 3, 1.0) for _ in range(20)} == {3}
