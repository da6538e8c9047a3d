"""The bundled 135M model through the transformers backend (slow: loads the model once)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
import xgrammar as xgr

from graphthink.planner import Planner, TransformersBackend
from gtdomain.decoding import plan_grammar

ENV = {"obj": ["Apple", "Knife", "Tomato", "TomatoSliced"], "rec": ["CounterTop", "Fridge", "Microwave"],
       "mov": ["Bowl"], "spec": ["Fridge", "Microwave"]}


@pytest.mark.slow
def test_constrained_generation_is_in_the_grammar_with_forced_tokens(alfred_domain, bundled_lm):
    backend = TransformersBackend()
    grammar = plan_grammar(alfred_domain, ENV, think="empty", min_steps=3, max_steps=4)
    planner = Planner(alfred_domain, backend, constrained=True, max_iterations=1)
    planner.grammar = lambda env: grammar
    result = planner.plan("Put a cold tomato slice on the counter.", ENV)
    out = result.raw[0]
    assert xgr.testing._is_grammar_accept_string(xgr.Grammar.from_ebnf(grammar), out), out
    assert result.first.verification.graph_ok and 3 <= len(result.first.verification.steps) <= 4
    stats = backend.last_stats[-1]
    assert stats.forced_tokens > 0 and stats.forward_passes < stats.new_tokens
    # the second prompt shares the static prefix: its KV cache is reused
    planner.plan("Put a cold apple in the fridge.", ENV)
    assert backend.last_stats[-1].cached_prompt_tokens > 400


@pytest.mark.slow
def test_cli_plan_json():
    cmd = [sys.executable, "-m", "graphthink.cli", "plan", "--instruction", "Put a hot apple on the counter.",
           "--objects", "Apple,CounterTop,Microwave", "--constrained", "--max-iterations", "1",
           "--max-new-tokens", "48", "--json"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    data = json.loads(proc.stdout)
    assert set(data) == {"plan", "checks", "task", "goal_unmet", "errors", "iterations", "seconds"}
    assert data["iterations"] == 1 and set(data["checks"]) == {"graph", "objects", "state", "goal"}
    c = data["checks"]
    passed = c["graph"] and c["objects"] and c["state"] and c["goal"] != "not_reached"
    assert proc.returncode == (0 if passed else 1)


@pytest.mark.slow
def test_batched_prefill_runs_a_shared_prefix_once(alfred_domain, bundled_lm, monkeypatch):
    import torch

    import graphthink.planner.backends as backends
    from graphthink.planner.prompting import PromptBuilder

    backend = TransformersBackend("base", dtype="float32")
    builder = PromptBuilder(alfred_domain, "task_graph")
    prompts = [builder.build(text, ENV) for text in ("Put a cold tomato slice on the counter.", "Chill an apple.",
                                                      "Put the bowl with a heated apple in it in the fridge.")]
    encoded = [backend.encode(p) for p in prompts]
    shared = backends.shared_prefix(encoded)
    assert shared > 400 and len({len(e) for e in encoded}) == 3  # the task graph is shared; the tails differ
    pad = backend.tok.pad_token_id
    with torch.no_grad():
        cache, logits, mask, positions = backend._prefill_batch(encoded, pad)
        monkeypatch.setattr(backends, "MIN_SHARED_PREFIX", 10**9)
        _, plain, plain_mask, plain_positions = backend._prefill_batch(encoded, pad)
    assert cache.get_seq_length() == mask.shape[1] == plain_mask.shape[1]  # the padding moved behind the prefix
    assert not mask[:, shared:].all() and not plain_mask[:, :shared].all()
    assert mask[:, :shared].all() and positions[:, -1].tolist() == plain_positions[:, -1].tolist()
    assert torch.allclose(logits, plain, atol=2e-3, rtol=1e-3)
    assert logits.argmax(-1).tolist() == plain.argmax(-1).tolist()
