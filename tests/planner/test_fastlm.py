"""The fused decoding engine computes the model's own function: logits equal transformers' forward on a small
random Llama (float32, exactly; bf16 + int8 one-token steps, closely), whatever the chunking of the tokens, with
cache reuse, cropping and growth; it refuses architectures it does not implement."""

from __future__ import annotations

import pytest
import torch

from graphthink.planner.fastlm import FastLlama


def _tiny_llama(dtype=torch.float32):
    from transformers import LlamaConfig, LlamaForCausalLM

    torch.manual_seed(0)
    cfg = LlamaConfig(vocab_size=97, hidden_size=64, intermediate_size=128, num_hidden_layers=2,
                      num_attention_heads=4, num_key_value_heads=2, max_position_embeddings=256,
                      tie_word_embeddings=True)
    return LlamaForCausalLM(cfg).to(dtype).eval()


def _reference(model, ids: list[int]) -> torch.Tensor:
    with torch.no_grad():
        return model(torch.tensor([ids])).logits[0].float()


IDS = [int(x) for x in torch.randint(0, 97, (40,), generator=torch.Generator().manual_seed(1))]


def test_float32_logits_equal_transformers_for_any_chunking():
    model = _tiny_llama()
    ref = _reference(model, IDS)
    engine = FastLlama(model)
    assert not engine.int8  # float32 weights: no int8 copies
    with torch.no_grad():
        cache = engine.new_cache(8)  # too small on purpose: the cache grows
        got = []
        for chunk in ([IDS[:17]], [IDS[17:18], IDS[18:19]], [IDS[19:23]], [[t] for t in IDS[23:]]):
            for ids in chunk:
                logits, cache = engine.forward(ids, cache)
                got.append((cache.n - 1, logits))
    assert cache.n == len(IDS) and cache.capacity >= len(IDS)
    for pos, logits in got:
        torch.testing.assert_close(logits, ref[pos], atol=1e-4, rtol=1e-4)


def test_a_copied_and_cropped_cache_continues_like_a_fresh_one():
    model = _tiny_llama()
    engine = FastLlama(model)
    ref = _reference(model, [*IDS[:20], 5, 6])
    with torch.no_grad():
        _, cache = engine.forward(IDS[:30], engine.new_cache(64))
        branch = cache.copy()
        branch.crop(20)
        logits, branch = engine.forward([5, 6], branch)
        again, cache = engine.forward([7], cache)  # the original is untouched by the branch
    torch.testing.assert_close(logits, ref[-1], atol=1e-4, rtol=1e-4)
    torch.testing.assert_close(again, _reference(model, [*IDS[:30], 7])[-1], atol=1e-4, rtol=1e-4)


def test_bf16_int8_steps_stay_close_to_transformers():
    model = _tiny_llama(torch.bfloat16)
    ref = _reference(model, IDS)
    engine = FastLlama(model, int8=True)
    assert engine.int8
    with torch.no_grad():
        logits, cache = engine.forward(IDS[:30], engine.new_cache(64))
        steps = [logits]
        for t in IDS[30:]:
            logits, cache = engine.forward([t], cache)
            steps.append(logits)
    for pos, logits in zip(range(29, len(IDS)), steps, strict=True):
        err = (logits - ref[pos]).abs().max() / ref[pos].abs().max()
        assert err < 0.05, (pos, float(err))


def test_unsupported_architectures_are_refused():
    from transformers import GPT2Config, GPT2LMHeadModel

    gpt2 = GPT2LMHeadModel(GPT2Config(n_layer=1, n_head=2, n_embd=32, vocab_size=50, n_positions=32))
    assert not FastLlama.supports(gpt2)
    with pytest.raises(ValueError, match="LlamaForCausalLM"):
        FastLlama(gpt2)
    biased = _tiny_llama()
    biased.config.attention_bias = True
    assert not FastLlama.supports(biased)
