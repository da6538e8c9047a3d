"""A KV cache for batched decoding whose appends write in place.

transformers' `DynamicLayer` appends a token by `torch.cat` of the whole layer cache: at batch 48 with a 770-token
task-graph prompt, every decoded token copies ~2 GB (float32) and the allocator hands pages back and forth to the
kernel (a base-model evaluation spent a third of its time in the kernel, 1.1e9 page faults). `RoomyLayer` keeps
keys and values in a buffer with spare room along the sequence (doubling when full), writes each step's states
into it and hands attention a view of the filled part: the same numbers, without the copies.
"""

from __future__ import annotations

import torch
from transformers.cache_utils import Cache, DynamicLayer

MIN_ROOM = 64


class RoomyLayer(DynamicLayer):
    """A `DynamicLayer` over a buffer with room to grow: `keys`/`values` are views of its first `n` positions."""

    def lazy_initialization(self, key_states: torch.Tensor, value_states: torch.Tensor) -> None:
        super().lazy_initialization(key_states, value_states)
        self._adopt(None, None)

    def _adopt(self, keys: torch.Tensor | None, values: torch.Tensor | None) -> None:
        """Make (keys, values), already the layer's states, the buffer (no spare room until the next append)."""
        self._buf_k, self._buf_v = keys, values
        self._n = 0 if keys is None or keys.numel() == 0 else keys.shape[-2]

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
        return self.keys, self.values

    def get_seq_length(self) -> int:
        return self._n if self.is_initialized else 0

    def crop(self, tokens_to_remove: int) -> None:
        super().crop(tokens_to_remove)
        if self.is_initialized:
            self._n = self.keys.shape[-2]

    def batch_repeat_interleave(self, repeats: int) -> None:
        super().batch_repeat_interleave(repeats)
        self._adopt(self.keys, self.values)

    def batch_select_indices(self, indices: torch.Tensor) -> None:
        super().batch_select_indices(indices)
        self._adopt(self.keys, self.values)

    def reset(self) -> None:
        super().reset()
        self._buf_k = self._buf_v = None
        self._n = 0


def roomy_cache() -> Cache:
    """A cache of `RoomyLayer`s, one per decoder layer, created on first use like `DynamicCache()`."""
    return Cache(layer_class_to_replicate=RoomyLayer)
