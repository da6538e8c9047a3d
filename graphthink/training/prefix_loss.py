"""The SFT loss with the prompt prefix a batch shares run once.

Every task-graph prompt of a domain opens with the same ~700 tokens (system turn, meta-classes, the graph, the
rules, the one-shot example); only the scene and the instruction differ. `shared_prefix_loss` runs that prefix
once, copies its KV cache to every row (a differentiable copy, so the gradient of every row flows back through
the one prefix pass) and runs each row's own tokens after it. The loss is the plain one: the mean NLL over the
completion tokens, which never lie in the prefix.
"""

from __future__ import annotations

from typing import Any

from graphthink.planner.backends import MIN_SHARED_PREFIX, shared_prefix

MIN_SHARED_FRACTION = 0.5  # bench/sft_step.py: the compact prompt shares 39 of 184 tokens and runs 0.92x shared


def prefix_length(input_ids, labels) -> int:
    """How many leading tokens every row shares and none of them is scored on (0 when too few to pay off: under
    `MIN_SHARED_PREFIX` tokens or under `MIN_SHARED_FRACTION` of the batch's width).

    The shared span stops one token before the first scored token of any row: that token's prediction comes from
    the position before it, which must run with the row's own tokens."""
    if input_ids.shape[0] < 2:
        return 0
    scored = (labels != -100).any(0).nonzero()
    first_scored = int(scored[0]) if scored.numel() else input_ids.shape[1]
    shared = min(shared_prefix(input_ids.tolist()), first_scored - 1)
    pays = shared >= MIN_SHARED_PREFIX and shared >= MIN_SHARED_FRACTION * input_ids.shape[1]
    return shared if pays else 0


def shared_prefix_loss(model, inputs: dict[str, Any]):
    """(loss, outputs) of a causal LM on a right-padded batch, the shared prefix computed once."""
    import torch
    from transformers import DynamicCache

    ids, labels = inputs["input_ids"], inputs["labels"]
    mask = inputs.get("attention_mask")
    shared = prefix_length(ids, labels)
    if shared == 0:
        outputs = model(**{**inputs, "use_cache": False})
        return outputs.loss, outputs
    rows, width = ids.shape
    cache = DynamicCache()
    model(input_ids=ids[:1, :shared], position_ids=torch.arange(shared)[None], cache=cache, use_cache=True,
          logits_to_keep=1)
    cache.batch_repeat_interleave(rows)
    positions = torch.arange(shared, width)[None].expand(rows, -1)
    outputs = model(input_ids=ids[:, shared:], attention_mask=mask, position_ids=positions, cache=cache,
                    use_cache=True, labels=labels[:, shared:])
    return outputs.loss, outputs
