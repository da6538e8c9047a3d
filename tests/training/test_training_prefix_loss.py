"""The SFT loss with the shared prompt prefix run once: the same loss and the same gradients as the plain
forward over whole rows, on task-graph prompts of real rows (bundled model + a fresh LoRA adapter)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _batch(tokenizer, domain, rows):
    """A right-padded prompt-completion batch as TRL's collator makes it: bench/sft_step.py's."""
    spec = importlib.util.spec_from_file_location("bench_sft_step", ROOT / "bench" / "sft_step.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench.batch_of(tokenizer, domain, rows, "task_graph")


def test_prefix_length_stops_before_the_first_scored_token():
    import torch

    from graphthink.training.prefix_loss import prefix_length

    ids = torch.tensor([[*range(40), 7, 8], [*range(40), 9, 9]])
    labels = torch.full_like(ids, -100)
    assert prefix_length(ids, labels) == 40  # rows differ from token 40 on
    labels[1, 30:] = ids[1, 30:]
    assert prefix_length(ids, labels) == 29  # token 30 is scored: its prediction needs position 29 per row
    labels[1, 10:] = ids[1, 10:]
    assert prefix_length(ids, labels) == 0  # too short a prefix to pay off
    assert prefix_length(ids[:1], torch.full_like(ids[:1], -100)) == 0  # one row: nothing to share


@pytest.mark.slow
def test_shared_prefix_loss_and_gradients_equal_the_plain_forward(bundled_lm, alfred_domain, alfred_rows):
    import copy

    import torch
    from peft import LoraConfig, get_peft_model

    from graphthink.training.prefix_loss import prefix_length, shared_prefix_loss

    base, tokenizer = bundled_lm
    model = get_peft_model(copy.deepcopy(base), LoraConfig(r=4, target_modules=["q_proj", "v_proj"],
                                                           init_lora_weights=False, task_type="CAUSAL_LM"))
    batch = _batch(tokenizer, alfred_domain, alfred_rows["train"][:3])
    assert prefix_length(batch["input_ids"], batch["labels"]) > 300  # the task graph is shared

    def loss_and_grads(fn):
        model.zero_grad()
        loss = fn()
        loss.backward()
        return loss.detach(), {n: p.grad.clone() for n, p in model.named_parameters() if p.requires_grad}

    plain, plain_grads = loss_and_grads(lambda: model(**batch, use_cache=False).loss)
    shared, shared_grads = loss_and_grads(lambda: shared_prefix_loss(model, batch)[0])
    assert torch.allclose(plain, shared, atol=1e-4), (plain, shared)
    for name, grad in plain_grads.items():
        assert torch.allclose(grad, shared_grads[name], atol=1e-4, rtol=1e-3), name
    assert any(g.abs().sum() > 0 for n, g in shared_grads.items() if "layers.0." in n)  # through the prefix too


def test_a_short_shared_prefix_is_not_worth_a_second_pass():
    import torch

    from graphthink.training.prefix_loss import prefix_length

    ids = torch.tensor([[*range(20), *range(100, 160)], [*range(20), *range(200, 260)]])  # 20 of 80 shared
    assert prefix_length(ids, torch.full_like(ids, -100)) == 0
