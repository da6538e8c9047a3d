"""The batched decoder's KV cache computes what transformers' DynamicCache does: the same logits, step after step
past its spare room, after a prefix is shared across the batch (repeated, or stored once and read by the
shared-prefix attention) and after rows leave it."""

from __future__ import annotations

import pytest
import torch
from transformers import DynamicCache

from graphthink.planner.batch_cache import (
    ATTENTION,
    MIN_ROOM,
    BatchCache,
    RoomyLayer,
    use_shared_prefix_attention,
)


def _tiny_llama():
    from transformers import LlamaConfig, LlamaForCausalLM

    torch.manual_seed(0)
    cfg = LlamaConfig(vocab_size=97, hidden_size=64, intermediate_size=128, num_hidden_layers=2,
                      num_attention_heads=4, num_key_value_heads=2, max_position_embeddings=512,
                      tie_word_embeddings=True)
    return LlamaForCausalLM(cfg).eval()


def _decode(model, cache, steps: int, share: bool = False) -> list[torch.Tensor]:
    """Prefill a shared prefix once, repeat it over 3 rows (or share it: `share`), add left-padded row tails,
    decode `steps` tokens greedily and drop row 1 halfway; the logits of every pass."""
    prefix = torch.arange(5, 25)[None]
    out = []
    with torch.no_grad():
        model(input_ids=prefix, position_ids=torch.arange(20)[None], cache=cache, use_cache=True)
        if share:
            cache.share_prefix(3)
        else:
            cache.batch_repeat_interleave(3)
        tails = torch.tensor([[0, 0, 31, 32], [0, 40, 41, 42], [50, 51, 52, 53]])
        mask = torch.cat([torch.ones(3, 20, dtype=torch.long), (tails != 0).long()], dim=1)
        positions = (mask.cumsum(-1) - 1).clamp(min=0)[:, 20:]
        res = model(input_ids=tails, attention_mask=mask, position_ids=positions, cache=cache,
                    use_cache=True)
        for step in range(steps):
            logits = res.logits[:, -1]
            out.append(logits)
            nxt = logits.argmax(-1, keepdim=True)
            if step == steps // 2:
                keep = torch.tensor([0, 2])
                cache.batch_select_indices(keep)
                mask, positions, nxt = mask[keep], positions[keep], nxt[keep]
            mask = torch.cat([mask, torch.ones(len(nxt), 1, dtype=mask.dtype)], dim=1)
            positions = positions[:, -1:] + 1
            res = model(input_ids=nxt, attention_mask=mask, position_ids=positions, cache=cache,
                        use_cache=True)
    return out


def test_batch_cache_logits_equal_dynamic_cache():
    model = _tiny_llama()
    steps = MIN_ROOM + 30  # past the first buffer's room: the buffer doubles mid-decode
    ref = _decode(model, DynamicCache(), steps)
    cache = BatchCache()
    got = _decode(model, cache, steps)
    assert len(got) == len(ref) == steps
    for a, b in zip(got, ref, strict=True):
        torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-5)
    layer = cache.layers[0]
    assert isinstance(layer, RoomyLayer)
    assert cache.get_seq_length() == 20 + 4 + steps
    assert layer.keys.shape[0] == 2  # the dropped row left the cache


def test_roomy_layer_appends_in_place():
    layer = RoomyLayer()
    k = torch.randn(1, 2, 3, 8)
    layer.update(k, k)
    buffer = layer.keys.untyped_storage().data_ptr()
    for _ in range(5):  # appends within the room do not reallocate
        keys, _ = layer.update(torch.randn(1, 2, 1, 8), torch.randn(1, 2, 1, 8))
        assert keys.untyped_storage().data_ptr() == buffer
    assert keys.shape == (1, 2, 8, 8)
    torch.testing.assert_close(keys[:, :, :3], k)


def test_shared_prefix_attention_logits_equal_repeated_prefix():
    model = _tiny_llama()
    steps = MIN_ROOM + 10
    ref = _decode(model, DynamicCache(), steps)
    use_shared_prefix_attention(model)
    assert model.config._attn_implementation == ATTENTION
    cache = BatchCache()
    got = _decode(model, cache, steps, share=True)
    for a, b in zip(got, ref, strict=True):
        torch.testing.assert_close(a, b, rtol=1e-4, atol=1e-4)
    layer = cache.layers[0]
    assert layer.prefix[0].shape[0] == 1 and layer.prefix[0].shape[2] == 20  # the prefix is stored once
    assert layer.keys.shape[0] == 2 and layer.keys.shape[2] == 4 + steps  # the rows' own positions
    assert cache.get_seq_length() == 20 + 4 + steps
    # without a shared prefix the model computes what it did with SDPA
    plain = torch.arange(3, 30)[None]
    with torch.no_grad():
        torch.testing.assert_close(model(plain).logits, _tiny_llama()(plain).logits)


def test_backend_rejects_unknown_batch_cache_before_loading_a_model():
    from graphthink.planner.backends import BATCH_CACHES, TransformersBackend

    with pytest.raises(ValueError, match="batch_cache must be one of shared, in_place, dynamic"):
        TransformersBackend("no-such-model", batch_cache="roomy")
    assert BATCH_CACHES == ("shared", "in_place", "dynamic")
