"""A fast one-sequence decoder for Llama-architecture models on CPU: the planner's latency path.

At batch 1 a decode step of the 135M model is ~211 separate matrix-vector products over bf16 weights, which
torch runs at ~6 GB/s, plus transformers' per-layer bookkeeping (~75 ms a token on this CPU). `FastLlama`
computes the same function with the projections fused (q|k|v and gate|up: 4 products a layer), a preallocated
KV cache, and, for one-token steps, int8 weight-only copies of the weights (symmetric, one scale per output
channel, `torch.ops.aten._weight_int8pack_mm`: ~2.7x the bandwidth of a bf16 product), also for passes of a
few tokens (a token and its drafted continuation). Longer passes (the prompt) use the bf16 weights, where the
matrix units are fast.

`FastLlama.supports(model)` says whether a transformers model can use it (LlamaForCausalLM with default RoPE, no
biases); the backend falls back to the model's own forward otherwise. The weights are shared with the model
(no copy) except the int8 ones (+1 byte a parameter).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

# Up to this many rows the int8 product reads half the bytes of the bf16 one and is faster on this CPU (a
# one-token step, a drafted continuation); longer passes (the prompt) use the bf16 weights and the matrix units.
INT8_ROWS = 4


class KVCache:
    """Keys and values of every layer for the first `n` positions, in tensors preallocated to `capacity`."""

    __slots__ = ("k", "n", "v")

    def __init__(self, k: list[torch.Tensor], v: list[torch.Tensor], n: int = 0):
        self.k, self.v, self.n = k, v, n

    @property
    def capacity(self) -> int:
        return self.k[0].shape[1]

    def crop(self, n: int) -> None:
        """Forget every position from `n` on."""
        self.n = min(self.n, n)

    def copy(self, capacity: int | None = None, length: int | None = None) -> KVCache:
        """An independent cache with the same first `length` positions (all `n` by default) and room for
        `capacity`."""
        n = self.n if length is None else min(self.n, length)
        cap = max(capacity or self.capacity, n)
        k, v = [], []
        for src_k, src_v in zip(self.k, self.v, strict=True):
            nk = src_k.new_empty((src_k.shape[0], cap, src_k.shape[2]))
            nv = src_v.new_empty((src_v.shape[0], cap, src_v.shape[2]))
            nk[:, :n] = src_k[:, :n]
            nv[:, :n] = src_v[:, :n]
            k.append(nk)
            v.append(nv)
        return KVCache(k, v, n)


class _Projection:
    """y = x W^T with W in the model's dtype, and an int8 weight-only copy (symmetric, one scale per output
    channel) used for inputs of up to INT8_ROWS rows."""

    __slots__ = ("q8", "scale", "weight")

    def __init__(self, weight: torch.Tensor, int8: bool):
        self.weight = weight
        self.q8 = self.scale = None
        if int8:
            w = weight.float()
            scale = (w.abs().amax(dim=1) / 127.0).clamp(min=1e-12).to(weight.dtype)
            self.q8 = torch.round(w / scale.float()[:, None]).clamp(-127, 127).to(torch.int8)
            self.scale = scale

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        if self.q8 is not None and x.shape[0] <= INT8_ROWS:
            return torch.ops.aten._weight_int8pack_mm(x, self.q8, self.scale)
        return F.linear(x, self.weight)


class _Layer:
    __slots__ = ("down", "gate_up", "ln1", "ln2", "o", "qkv")

    def __init__(self, layer, int8: bool):
        att, mlp = layer.self_attn, layer.mlp
        self.ln1 = layer.input_layernorm.weight.detach()
        self.ln2 = layer.post_attention_layernorm.weight.detach()
        self.qkv = _Projection(torch.cat([att.q_proj.weight, att.k_proj.weight, att.v_proj.weight]).detach(), int8)
        self.o = _Projection(att.o_proj.weight.detach(), int8)
        self.gate_up = _Projection(torch.cat([mlp.gate_proj.weight, mlp.up_proj.weight]).detach(), int8)
        self.down = _Projection(mlp.down_proj.weight.detach(), int8)


class FastLlama:
    """`forward(ids, cache) -> logits` of the last position (float32), for one sequence, extending `cache`."""

    def __init__(self, model, int8: bool = True):
        if not self.supports(model):
            raise ValueError(f"{type(model).__name__}: FastLlama needs a LlamaForCausalLM with default RoPE and no "
                             "biases")
        cfg = model.config
        self.dtype = model.dtype
        self.int8 = int8 and self.dtype == torch.bfloat16  # the int8 kernel is only fast with bf16 activations
        self.heads, self.kv_heads = cfg.num_attention_heads, cfg.num_key_value_heads
        self.head_dim = getattr(cfg, "head_dim", None) or cfg.hidden_size // cfg.num_attention_heads
        self.eps = cfg.rms_norm_eps
        body = model.model
        self.embed = body.embed_tokens.weight.detach()
        self.layers = [_Layer(layer, self.int8) for layer in body.layers]
        self.norm = body.norm.weight.detach()
        self.lm_head = _Projection(model.lm_head.weight.detach(), self.int8)
        theta = _rope_theta(cfg)
        inv_freq = 1.0 / (theta ** (torch.arange(0, self.head_dim, 2, dtype=torch.float) / self.head_dim))
        self._inv_freq = inv_freq
        self._cos = self._sin = torch.empty(0)
        self._rope_table(2048)

    @staticmethod
    def supports(model) -> bool:
        cfg = getattr(model, "config", None)
        if cfg is None or getattr(cfg, "model_type", None) != "llama" or not hasattr(model, "lm_head"):
            return False
        if getattr(cfg, "attention_bias", False) or getattr(cfg, "mlp_bias", False):
            return False
        if getattr(cfg, "hidden_act", "silu") != "silu" or getattr(cfg, "pretraining_tp", 1) != 1:
            return False
        return _rope_theta(cfg) is not None

    def _rope_table(self, length: int) -> None:
        if self._cos.shape[0] >= length:
            return
        freqs = torch.arange(length, dtype=torch.float)[:, None] * self._inv_freq[None]
        emb = torch.cat((freqs, freqs), dim=-1)
        self._cos, self._sin = emb.cos().to(self.dtype), emb.sin().to(self.dtype)

    def new_cache(self, capacity: int) -> KVCache:
        shape = (self.kv_heads, capacity, self.head_dim)
        return KVCache([torch.empty(shape, dtype=self.dtype) for _ in self.layers],
                       [torch.empty(shape, dtype=self.dtype) for _ in self.layers])

    def _rmsnorm(self, x: torch.Tensor, weight: torch.Tensor) -> torch.Tensor:
        h = x.float()
        h = h * torch.rsqrt(h.pow(2).mean(-1, keepdim=True) + self.eps)
        return weight * h.to(x.dtype)

    @staticmethod
    def _rotate(x: torch.Tensor, cos: torch.Tensor, sin: torch.Tensor) -> torch.Tensor:
        half = x.shape[-1] // 2
        rotated = torch.cat((-x[..., half:], x[..., :half]), dim=-1)
        return x * cos + rotated * sin

    def forward(self, ids: list[int], cache: KVCache, every: bool = False) -> tuple[torch.Tensor, KVCache]:
        """Run `ids` after the cache's positions; returns the last position's logits (every position's, one row
        each, with `every`) and the (same, or a larger) cache, now holding those positions too."""
        t, n = len(ids), cache.n
        if n + t > cache.capacity:
            cache = cache.copy(capacity=2 * (n + t))
        self._rope_table(n + t)
        cos, sin = self._cos[n: n + t], self._sin[n: n + t]
        heads, kvh, hd = self.heads, self.kv_heads, self.head_dim
        mask = None
        if t > 1:  # causal within the new tokens, everything before them visible
            mask = torch.arange(n + t)[None, :] <= torch.arange(n, n + t)[:, None]
        x = self.embed[torch.tensor(ids)]
        for i, layer in enumerate(self.layers):
            h = self._rmsnorm(x, layer.ln1)
            q, k, v = layer.qkv(h).split([heads * hd, kvh * hd, kvh * hd], dim=-1)
            q = self._rotate(q.view(t, heads, hd).transpose(0, 1), cos, sin)
            cache.k[i][:, n: n + t] = self._rotate(k.view(t, kvh, hd).transpose(0, 1), cos, sin)
            cache.v[i][:, n: n + t] = v.view(t, kvh, hd).transpose(0, 1)
            att = F.scaled_dot_product_attention(q[None], cache.k[i][None, :, : n + t], cache.v[i][None, :, : n + t],
                                                 attn_mask=mask, enable_gqa=True)
            x = x + layer.o(att[0].transpose(0, 1).reshape(t, heads * hd))
            h = self._rmsnorm(x, layer.ln2)
            gate, up = layer.gate_up(h).chunk(2, dim=-1)
            x = x + layer.down(F.silu(gate) * up)
        cache.n = n + t
        logits = self.lm_head(self._rmsnorm(x if every else x[-1:], self.norm)).float()
        return (logits if every else logits[0]), cache


def _rope_theta(cfg) -> float | None:
    """RoPE base of a default (unscaled) rotary embedding, else None."""
    params = getattr(cfg, "rope_parameters", None) or {}
    scaling = getattr(cfg, "rope_scaling", None)
    kind = params.get("rope_type", "default") if isinstance(params, dict) else "default"
    if kind != "default" or (isinstance(scaling, dict) and scaling.get("rope_type", "default") != "default"):
        return None
    theta = params.get("rope_theta") if isinstance(params, dict) else None
    return float(theta if theta is not None else getattr(cfg, "rope_theta", 10000.0))
