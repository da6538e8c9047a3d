"""The CPU GRPO trainer's scoring pass: the log-probs of the sampled tokens (under bf16 autocast where the CPU has
it) match the float32 log-softmax of the full forward at temperature T, token for token."""

from __future__ import annotations

import pytest


@pytest.mark.slow
def test_cpu_grpo_logps_match_a_float32_forward(bundled_lm):
    import torch

    from graphthink.training.grpo import _trainer_class

    if torch.cuda.is_available():
        pytest.skip("the CPU trainer applies only without CUDA")
    model, tokenizer = bundled_lm
    cls = _trainer_class()
    assert cls.__name__ == "CpuGRPOTrainer"
    trainer = cls.__new__(cls)  # the scoring method needs only the sampling temperature
    trainer.temperature = 0.7
    texts = ["Plan: PickupObject(Apple), PutObject(Apple, Fridge)", "Heat the egg and carry it in a bowl"]
    batch = tokenizer(texts, return_tensors="pt", padding=True, padding_side="left")  # real tokens at the end
    keep = 6
    with torch.no_grad():
        logps, entropies, aux = trainer._get_per_token_logps_and_entropies(
            model, batch["input_ids"], batch["attention_mask"], keep, batch_size=1, compute_entropy=True,
            pixel_values=None)
        logits = model(**batch).logits.float()[:, -keep - 1:-1] / trainer.temperature
        want = torch.log_softmax(logits, -1).gather(-1, batch["input_ids"][:, -keep:, None]).squeeze(-1)
    assert logps.shape == (2, keep) and entropies.shape == (2, keep) and aux is None
    real = batch["attention_mask"][:, -keep:].bool()  # padding has no log-prob to match
    # bf16 keeps ~3 significant digits: an absolute bound for likely tokens, a relative one for unlikely ones
    assert torch.allclose(logps[real], want[real], atol=0.15, rtol=0.02), (logps - want)[real].abs().max()
    assert (entropies[real] > 0).all()
    with pytest.raises(ValueError, match="text-only"):
        trainer._get_per_token_logps_and_entropies(model, batch["input_ids"], batch["attention_mask"], keep,
                                                   pixel_values=torch.zeros(1))
