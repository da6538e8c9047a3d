"""A KV cache for batched decoding: appends write in place, and a prefix every row shares is stored once.

transformers' `DynamicLayer` appends a token by `torch.cat` of the whole layer cache: at batch 48 with a 1,000-token
task-graph prompt, every decoded token copies ~2 GB (float32) and the allocator hands pages back and forth to the
kernel (a base-model evaluation spent a third of its time in the kernel, 1.1e9 page faults). `RoomyLayer` keeps
keys and values in a buffer with spare room along the sequence (doubling when full), writes each step's states
into it and hands attention a view of the filled part.

A batch's prompts share a prefix (the system turn; a task-graph prompt's graph, ~840 tokens). `BatchCache.
share_prefix(n)` keeps the prefix's keys and values once, for `n` rows, instead of `n` copies: the rows' own
positions go to the per-row buffer, and the returned keys carry the shared part (`PREFIX_ATTR`) for
`shared_prefix_attention`, which reads it once for the whole batch in a one-token step (the decode loop) and
expands it for longer passes. `use_shared_prefix_attention(model)` switches a model to it; without a shared
prefix it is transformers' SDPA attention.
"""

from __future__ import annotations

import torch
from transformers import AttentionInterface
from transformers.cache_utils import Cache, DynamicLayer
from transformers.integrations.sdpa_attention import sdpa_attention_forward
from transformers.masking_utils import AttentionMaskInterface, sdpa_mask

MIN_ROOM = 64
PREFIX_ATTR = "graphthink_shared_prefix"  # on the keys a layer returns: (prefix keys, prefix values), batch 1
ATTENTION = "graphthink_shared_prefix"  # the attention implementation's registered name


class RoomyLayer(DynamicLayer):
    """A `DynamicLayer` over a buffer with room to grow: `keys`/`values` are views of its first `n` positions,
    after an optional prefix shared by every row (`share`)."""

    def lazy_initialization(self, key_states: torch.Tensor, value_states: torch.Tensor) -> None:
        super().lazy_initialization(key_states, value_states)
        self.prefix: tuple[torch.Tensor, torch.Tensor] | None = None
        self._adopt(None, None)

    def _adopt(self, keys: torch.Tensor | None, values: torch.Tensor | None) -> None:
        """Make (keys, values), already the layer's own states, the buffer (no spare room until the next append)."""
        self._buf_k, self._buf_v = keys, values
        self._n = 0 if keys is None or keys.numel() == 0 else keys.shape[-2]

    def _shared(self, keys: torch.Tensor, values: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        if self.prefix is not None:
            setattr(keys, PREFIX_ATTR, self.prefix)
        return keys, values

    def update(self, key_states: torch.Tensor, value_states: torch.Tensor, *args, **kwargs
               ) -> tuple[torch.Tensor, torch.Tensor]:
        if not self.is_initialized:
            self.lazy_initialization(key_states, value_states)
        n, add = self._n, key_states.shape[-2]
        buf = self._buf_k
        if buf is None or n + add > buf.shape[-2] or buf.shape[:-2] != key_states.shape[:-2]:
            room = max(MIN_ROOM, 2 * (n + add))
            new_k = key_states.new_empty((*key_states.shape[:-2], room, key_states.shape[-1]))
            new_v = value_states.new_empty((*value_states.shape[:-2], room, value_states.shape[-1]))
            if n:
                new_k[..., :n, :] = self._buf_k[..., :n, :]
                new_v[..., :n, :] = self._buf_v[..., :n, :]
            self._buf_k, self._buf_v = new_k, new_v
        self._buf_k[..., n:n + add, :] = key_states
        self._buf_v[..., n:n + add, :] = value_states
        self._n = n + add
        self.keys, self.values = self._buf_k[..., :self._n, :], self._buf_v[..., :self._n, :]
        return self._shared(self.keys, self.values)

    def share(self, rows: int) -> None:
        """Make the positions so far (one row) the prefix of `rows` rows, stored once; the rows' own positions
        start empty."""
        if self._n and self.keys.shape[0] != 1:
            raise ValueError(f"a shared prefix comes from one row, not {self.keys.shape[0]}")
        if self.prefix is not None:
            raise ValueError("the cache already has a shared prefix")
        k, v = self.keys, self.values
        self.prefix = (k.contiguous(), v.contiguous())
        self.keys = k.new_empty((rows, k.shape[1], 0, k.shape[3]))
        self.values = v.new_empty((rows, v.shape[1], 0, v.shape[3]))
        self._adopt(None, None)

    def get_seq_length(self) -> int:
        if not self.is_initialized:
            return 0
        return self._n + (self.prefix[0].shape[-2] if self.prefix is not None else 0)

    def crop(self, tokens_to_remove: int) -> None:
        if self.prefix is not None:
            raise ValueError("a cache with a shared prefix cannot be cropped")
        super().crop(tokens_to_remove)
        if self.is_initialized:
            self._n = self.keys.shape[-2]

    def batch_repeat_interleave(self, repeats: int) -> None:
        if self.prefix is not None:
            raise ValueError("a cache with a shared prefix is repeated by share_prefix, once")
        super().batch_repeat_interleave(repeats)
        self._adopt(self.keys, self.values)

    def batch_select_indices(self, indices: torch.Tensor) -> None:
        if self._n:
            super().batch_select_indices(indices)
        else:
            self.keys, self.values = self.keys[indices], self.values[indices]
        self._adopt(self.keys, self.values)

    def reset(self) -> None:
        super().reset()
        self.prefix = None
        self._adopt(None, None)


class BatchCache(Cache):
    """A cache of `RoomyLayer`s, one per decoder layer, created on first use like `DynamicCache()`."""

    def __init__(self) -> None:
        super().__init__(layer_class_to_replicate=RoomyLayer)

    def share_prefix(self, rows: int) -> None:
        """The one row cached so far becomes the shared prefix of `rows` rows (instead of `rows` copies)."""
        for layer in self.layers:
            layer.share(rows)


def shared_prefix_attention(module: torch.nn.Module, query: torch.Tensor, key: torch.Tensor, value: torch.Tensor,
                            attention_mask: torch.Tensor | None, dropout: float = 0.0, scaling: float | None = None,
                            **kwargs) -> tuple[torch.Tensor, None]:
    """SDPA attention over [shared prefix | each row's own keys]; the prefix is visible to every query (it precedes
    every row's padding and tokens). A one-token step reads the prefix once for the batch."""
    prefix = getattr(key, PREFIX_ATTR, None)
    if prefix is None:
        return sdpa_attention_forward(module, query, key, value, attention_mask, dropout=dropout, scaling=scaling,
                                      **kwargs)
    pk, pv = prefix
    rows, heads, q_len, dim = query.shape
    if q_len > 1:  # a longer pass (the rows' own prompt tokens): expand the prefix and attend as usual
        key = torch.cat([pk.expand(rows, -1, -1, -1), key], dim=2)
        value = torch.cat([pv.expand(rows, -1, -1, -1), value], dim=2)
        return sdpa_attention_forward(module, query, key, value, attention_mask, dropout=dropout, scaling=scaling,
                                      **kwargs)
    kv_heads, p_len = pk.shape[1], pk.shape[2]
    groups = heads // kv_heads
    scale = scaling if scaling is not None else dim ** -0.5
    q = query.reshape(rows, kv_heads, groups, dim)  # one token: the heads of a kv head act as its queries
    # the prefix, once for all rows: (kv_heads, rows * groups, dim) @ (kv_heads, dim, p_len)
    q_by_head = q.transpose(0, 1).reshape(kv_heads, rows * groups, dim)
    s_prefix = torch.bmm(q_by_head, pk[0].transpose(1, 2)).view(kv_heads, rows, groups, p_len).transpose(0, 1)
    s_own = torch.matmul(q, key.transpose(2, 3))  # (rows, kv_heads, groups, own)
    scores = torch.cat([s_prefix, s_own], dim=-1) * scale
    if attention_mask is not None:
        visible = attention_mask[..., -key.shape[2]:] if attention_mask.shape[-1] > key.shape[2] else attention_mask
        own_mask = visible.reshape(rows, 1, 1, -1)
        if own_mask.dtype == torch.bool:
            scores[..., p_len:] = scores[..., p_len:].masked_fill(~own_mask, float("-inf"))
        else:
            scores[..., p_len:] = scores[..., p_len:] + own_mask
    probs = torch.softmax(scores.float(), dim=-1).to(value.dtype)
    p_prefix = probs[..., :p_len].transpose(0, 1).reshape(kv_heads, rows * groups, p_len)
    out = torch.bmm(p_prefix, pv[0]).view(kv_heads, rows, groups, dim).transpose(0, 1)
    out = out + torch.matmul(probs[..., p_len:], value)
    return out.reshape(rows, heads, 1, dim).transpose(1, 2).contiguous(), None


AttentionInterface.register(ATTENTION, shared_prefix_attention)
AttentionMaskInterface.register(ATTENTION, sdpa_mask)


def use_shared_prefix_attention(model) -> None:
    """Switch `model` (a transformers causal LM) to `shared_prefix_attention`: the same as SDPA wherever a cache
    holds no shared prefix."""
    model.config._attn_implementation = ATTENTION
