"""LLM backends behind one interface: `generate(prompts, max_new_tokens, temperature=..., constraint=...)`.

- TransformersBackend: a local causal LM (graphthink.models), greedy or sampled. One prompt: a prompt-prefix KV
  cache (the static part of the planning prompt is computed once) and grammar-constrained decoding with
  xgrammar, jumping forward by drafting the forced text and letting the model verify it in the same forward
  pass (a drafted token is kept only where the model itself writes it, so `)"` + `,` stays the `)",` the model
  was trained on and no plan changes). Several prompts: one batched forward pass per token, a matcher per row.
- OpenAIBackend: any OpenAI-compatible chat-completions server (vLLM, llama.cpp, `graphthink serve`), with
  timeouts, retries with backoff and a one-line error when the server is down.
- ScriptedBackend: returns given outputs; for tests only.

A prompt is a string (sent as one user message) or a list of chat messages. `constraint` is an EBNF grammar
(gtdomain.decoding.plan_grammar), a PlanConstraint (the grammar plus the state-aware step oracle, see
graphthink.planner.constraint), a list of those (one per prompt), or None (unconstrained).
"""

from __future__ import annotations

import copy
import json
import time
import urllib.error
import urllib.request
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol, Union

from graphthink.planner.constraint import PlanConstraint, StepFilter

Prompt = Union[str, list]  # noqa: UP007 - runtime alias
Constraint = Union[str, PlanConstraint, None]  # noqa: UP007 - runtime alias
STOP_TEXT = "</answer>"
CONTRACT_PREFIX = "<think>"
MAX_DRAFT = 12  # drafted tokens per forward pass at most
MIN_SHARED_PREFIX = 16  # batched prefill runs a prefix this long or longer that all prompts share once
# the batched decoder's KV cache: in place with the shared prompt prefix stored once (the default), in place with
# the prefix copied to every row, or transformers' DynamicCache (bench/batch_cache.py sets them side by side)
BATCH_CACHES = ("shared", "in_place", "dynamic")
PRUNE_AT = 0.75  # batched decoding drops finished rows once at most this share of the batch is still writing
STEP_END, NEXT_STEP = ')"', ', "'  # a plan step's closing text, and the separator a next step starts with


def shared_prefix(rows: Sequence[Sequence[int]]) -> int:
    """The length of the longest prefix all `rows` share."""
    n = min(len(r) for r in rows)
    for k in range(n):
        if any(r[k] != rows[0][k] for r in rows):
            return k
    return n


def finished(text: str, contract_prefix: str | None) -> bool:
    """Stop generating: the answer is closed, or the text can no longer begin with `contract_prefix` (such an
    output fails parsing whatever follows, so the rest would be wasted compute)."""
    if STOP_TEXT in text:
        return True
    head = text.lstrip()
    return bool(contract_prefix and head) and not (head.startswith(contract_prefix) or
                                                   contract_prefix.startswith(head))


class BackendError(RuntimeError):
    """A backend could not produce output (server down, bad response); the message is one line."""


@dataclass(frozen=True)
class GenStats:
    """One generation: new tokens, how many of them were forced (jump-forward), model forward passes, seconds."""

    new_tokens: int
    forced_tokens: int
    forward_passes: int
    prompt_tokens: int
    cached_prompt_tokens: int
    seconds: float
    prefill_seconds: float = 0.0

    @property
    def decode_tokens_per_second(self) -> float:
        dt = self.seconds - self.prefill_seconds
        return self.new_tokens / dt if dt > 0 else 0.0


class Backend(Protocol):
    name: str

    def generate(self, prompts: Sequence[Prompt], max_new_tokens: int = 256, *, temperature: float = 0.0,
                 constraint: Constraint | list[Constraint] = None) -> list[str]: ...


def as_messages(prompt: Prompt) -> list[dict]:
    return [{"role": "user", "content": prompt}] if isinstance(prompt, str) else list(prompt)


class ScriptedBackend:
    """Test double: returns `outputs` in order (cycling the last), or calls `fn(prompt)`. Records prompts."""

    name = "scripted"

    def __init__(self, outputs: Sequence[str] | Callable[[Prompt], str]):
        self._fn = outputs if callable(outputs) else None
        self._outputs = list(outputs) if not callable(outputs) else []
        self.prompts: list[Prompt] = []
        self.constraints: list[str | None] = []

    def generate(self, prompts, max_new_tokens=256, *, temperature=0.0, constraint=None):
        out = []
        per_row = constraint if isinstance(constraint, list) else [constraint] * len(prompts)
        for p, c in zip(prompts, per_row, strict=True):
            self.prompts.append(p)
            self.constraints.append(c.grammar if isinstance(c, PlanConstraint) else c)
            if self._fn is not None:
                out.append(self._fn(p))
            else:
                i = min(len(self.prompts) - 1, len(self._outputs) - 1)
                out.append(self._outputs[i] if i >= 0 else "")
        return out


class OpenAIBackend:
    """Chat completions over HTTP. `grammar_field` names the request field that carries the constraint
    ("grammar" for llama.cpp and `graphthink serve`, "guided_grammar" for older vLLM)."""

    name = "openai"

    def __init__(self, base_url: str, model: str = "default", api_key: str | None = None, timeout: float = 120.0,
                 retries: int = 3, backoff: float = 0.5, grammar_field: str = "grammar"):
        self.base_url = base_url.rstrip("/")
        self.model, self.api_key, self.timeout = model, api_key, timeout
        self.retries, self.backoff, self.grammar_field = max(1, retries), backoff, grammar_field

    def _post(self, body: dict) -> dict:
        url = self.base_url + "/chat/completions"
        headers = {"Content-Type": "application/json"}
        if self.api_key:
            headers["Authorization"] = f"Bearer {self.api_key}"
        data = json.dumps(body).encode()
        last = ""
        for attempt in range(self.retries):
            if attempt:
                time.sleep(self.backoff * 2 ** (attempt - 1))
            try:
                req = urllib.request.Request(url, data=data, headers=headers, method="POST")
                with urllib.request.urlopen(req, timeout=self.timeout) as resp:
                    return json.loads(resp.read().decode("utf-8"))
            except urllib.error.HTTPError as err:
                detail = err.read().decode("utf-8", "replace")[:200].replace("\n", " ")
                last = f"HTTP {err.code}: {detail}"
                if err.code < 500 and err.code != 429:
                    break
            except urllib.error.URLError as err:
                last = f"cannot reach the model server ({err.reason})"
            except (TimeoutError, OSError) as err:
                last = f"no answer within {self.timeout:g} s ({err.__class__.__name__})"
            except ValueError as err:
                last = f"the server's answer is not JSON ({err})"
        raise BackendError(f"{url}: {last} after {attempt + 1} attempt(s)")

    def generate(self, prompts, max_new_tokens=256, *, temperature=0.0, constraint=None):
        out = []
        per_row = constraint if isinstance(constraint, list) else [constraint] * len(prompts)
        for p, c in zip(prompts, per_row, strict=True):
            body = {"model": self.model, "messages": as_messages(p), "max_tokens": max_new_tokens,
                    "temperature": temperature}
            if c is not None:  # a server gets the grammar; state-aware filtering needs a local backend
                body[self.grammar_field] = c.grammar if isinstance(c, PlanConstraint) else c
            reply = self._post(body)
            try:
                out.append(reply["choices"][0]["message"]["content"] or "")
            except (KeyError, IndexError, TypeError) as err:
                raise BackendError(f"{self.base_url}: malformed chat completion (missing {err})") from None
        return out


class TransformersBackend:
    """A local causal LM. Single prompts use an own decoding loop (prefix KV cache, xgrammar masks, jump-forward,
    the fused engine); several prompts at once share one batched loop (`decode_batch`: left padding, one KV cache,
    each row with its own grammar matcher and state-aware filter)."""

    name = "transformers"

    def __init__(self, model: str | None = None, threads: int | None = 1, jump_forward: bool = True,
                 seed: int = 0, grammar_cache: int = 64, contract_prefix: str | None = CONTRACT_PREFIX,
                 dtype: str = "auto", fast: bool = True, int8: bool = True, batch_cache: str = "shared"):
        import torch

        from graphthink.models import bf16_supported, load_causal_lm
        from graphthink.planner.batch_cache import use_shared_prefix_attention
        from graphthink.planner.fastlm import FastLlama

        if dtype not in ("auto", "float32", "bfloat16"):
            raise ValueError(f"dtype must be auto, float32 or bfloat16, not {dtype!r}")
        if batch_cache not in BATCH_CACHES:
            raise ValueError(f"batch_cache must be one of {', '.join(BATCH_CACHES)}, not {batch_cache!r}")
        if dtype == "auto":  # bf16 weights: 1.5-2x faster decoding with AMX-BF16, the same plans (BENCHMARKS.md)
            dtype = "bfloat16" if bf16_supported() else "float32"
        loaded, tok = load_causal_lm(model, dtype=getattr(torch, dtype), threads=threads)
        self._setup(loaded, tok, model or "smollm2-135m-instruct", batch_cache, jump_forward, seed, grammar_cache,
                    contract_prefix)
        # one-prompt decoding through the fused engine where the architecture allows (see fastlm)
        self.engine = FastLlama(self.model, int8=int8) if fast and FastLlama.supports(self.model) else None
        if batch_cache == "shared":  # batched decoding reads a batch's shared prompt prefix once
            use_shared_prefix_attention(self.model)

    @classmethod
    def around(cls, model, tok, *, seed: int = 0, contract_prefix: str | None = CONTRACT_PREFIX
               ) -> TransformersBackend:
        """A backend that decodes with a model already in memory, left as it is (the policy a GRPO run trains:
        no fused engine, no attention of our own, the prompt prefix copied to every batch row)."""
        self = cls.__new__(cls)
        self._setup(model, tok, getattr(model.config, "_name_or_path", "") or "in-memory", "in_place", False, seed,
                    64, contract_prefix)
        return self

    def _setup(self, model, tok, name: str, batch_cache: str, jump_forward: bool, seed: int, grammar_cache: int,
               contract_prefix: str | None) -> None:
        import torch

        self.torch = torch
        self.model, self.tok, self.model_name = model, tok, name
        self.engine = None
        self.batch_cache = batch_cache
        self.jump_forward = jump_forward
        self.contract_prefix = contract_prefix
        self.generator = torch.Generator().manual_seed(seed)
        stop = {self.tok.eos_token_id, self.tok.convert_tokens_to_ids("<|im_end|>")}
        self.stop_ids = {s for s in stop if isinstance(s, int) and s >= 0}
        self._prefix_ids: list[int] = []
        self._prefix_cache = None
        self._compiler = None
        self._vocab = 0
        self._grammars: OrderedDict[str, object] = OrderedDict()
        self._grammar_cache = grammar_cache
        self._texts: list[str] | None = None
        self.last_stats: list[GenStats] = []

    # -- prompts and caches
    def encode(self, prompt: Prompt) -> list[int]:
        ids = self.tok.apply_chat_template(as_messages(prompt), add_generation_prompt=True, tokenize=True)
        if isinstance(ids, dict) or hasattr(ids, "input_ids"):
            ids = ids["input_ids"]
        return list(ids)

    def _compiled(self, grammar: str):
        import xgrammar as xgr

        if self._compiler is None:
            info = xgr.TokenizerInfo.from_huggingface(self.tok, vocab_size=self.model.config.vocab_size,
                                                      stop_token_ids=sorted(self.stop_ids))
            self._compiler = xgr.GrammarCompiler(info)
            self._vocab = info.vocab_size
        hit = self._grammars.get(grammar)
        if hit is None:
            hit = self._compiler.compile_grammar(grammar)
            self._grammars[grammar] = hit
            if len(self._grammars) > self._grammar_cache:
                self._grammars.popitem(last=False)
        else:
            self._grammars.move_to_end(grammar)
        return hit

    def use_engine(self, engine) -> None:
        """Decode single prompts with `engine` (a FastLlama, or None for transformers' forward); the prompt-prefix
        cache is dropped, its type depends on the engine."""
        self.engine = engine
        self._prefix_ids, self._prefix_cache = [], None

    def _forward(self, ids: list[int], cache):
        if self.engine is not None:
            return self.engine.forward(ids, cache)
        out = self.model(self.torch.tensor([ids]), cache=cache, use_cache=True, logits_to_keep=1)
        return out.logits[0, -1].float(), out.cache

    def _prefill(self, ids: list[int], room: int):
        """Logits after the prompt, reusing the KV cache of the longest common prefix with the last prompt;
        the cache has room for `room` more tokens."""
        from transformers import DynamicCache

        n = 0
        for a, b in zip(self._prefix_ids, ids[:-1], strict=False):
            if a != b:
                break
            n += 1
        if not n or self._prefix_cache is None:
            n = 0
            cache = self.engine.new_cache(len(ids) + room) if self.engine is not None else DynamicCache()
        elif self.engine is not None:
            cache = self._prefix_cache.copy(capacity=len(ids) + room, length=n)
        else:
            cache = copy.deepcopy(self._prefix_cache)
            if n < len(self._prefix_ids):
                cache.crop(n - len(self._prefix_ids))
        logits, cache = self._forward(ids[n:], cache)
        saved = cache.copy() if self.engine is not None else copy.deepcopy(cache)
        self._prefix_ids, self._prefix_cache = list(ids), saved
        return logits, cache, n

    # -- constraints
    def token_text(self, token: int) -> str:
        """The text a token adds (decoded once per token id)."""
        if self._texts is None:
            self._texts = [self.tok.decode([t]) for t in range(len(self.tok))]
        return self._texts[token] if token < len(self._texts) else ""

    @staticmethod
    def _unpack(constraint: str | PlanConstraint) -> tuple[str, StepFilter | None]:
        if isinstance(constraint, PlanConstraint):
            return constraint.grammar, StepFilter(constraint.next_steps) if constraint.next_steps else None
        return constraint, None

    def _draft(self, matcher, step_filter: StepFilter | None, out: list[int]) -> list[int]:
        """Tokens proposed for what follows: the forced continuation (the grammar's forced string, or the longer
        one the step filter forces inside a step) and, where it closes a step, the opening of the next one;
        tokenized with the text before it. The model verifies each one."""
        text = matcher.find_jump_forward_string()
        if step_filter is not None and len(more := step_filter.forced()) > len(text):
            text = more
        if not text:
            return []
        if text.endswith(STEP_END):  # a step closes: guess that another follows (verified like the rest)
            text += NEXT_STEP
        head = self.tok.decode(out[-8:]) if out else ""
        mine = self.tok.encode(head, add_special_tokens=False) if head else []
        ids = self.tok.encode(head + text, add_special_tokens=False)
        ids = ids[len(mine):] if ids[: len(mine)] == mine else self.tok.encode(text, add_special_tokens=False)
        return ids[:MAX_DRAFT]

    def _filter_logits(self, logits, mask_row, step_filter: StepFilter) -> None:
        """State-aware mask: of the tokens the grammar allows, keep those the step filter admits (if any)."""
        torch = self.torch
        bits = ((mask_row.unsqueeze(-1) >> torch.arange(32, dtype=torch.int32)) & 1).flatten()[: logits.shape[-1]]
        allowed = bits.nonzero().flatten().tolist()
        keep = [t for t in allowed if step_filter.admits(self.token_text(t))]
        if keep and len(keep) < len(allowed):
            drop = torch.ones(logits.shape[-1], dtype=torch.bool)
            drop[keep] = False
            logits.masked_fill_(drop, float("-inf"))

    # -- decoding
    def _pick(self, logits, temperature: float) -> int:
        if temperature <= 0:
            return int(self.torch.argmax(logits))
        probs = self.torch.softmax(logits / temperature, dim=-1)
        return int(self.torch.multinomial(probs, 1, generator=self.generator))

    def _verify(self, logits, proposal: int, temperature: float) -> int:
        """The token the model writes where `proposal` was drafted: greedy, its argmax; sampled, the proposal
        with its probability, else a draw from the rest (speculative sampling with a one-token draft), so a
        draft never changes the distribution of what is written."""
        if temperature <= 0:
            return int(self.torch.argmax(logits))
        probs = self.torch.softmax(logits / temperature, dim=-1)
        if float(self.torch.rand((), generator=self.generator)) < float(probs[proposal]):
            return proposal
        probs[proposal] = 0.0
        if float(probs.sum()) <= 0:
            return proposal
        return int(self.torch.multinomial(probs / probs.sum(), 1, generator=self.generator))

    def _forward_all(self, ids: list[int], cache):
        """Logits of every position of `ids` (one row each) and the extended cache."""
        if self.engine is not None:
            return self.engine.forward(ids, cache, every=True)
        out = self.model(self.torch.tensor([ids]), cache=cache, use_cache=True, logits_to_keep=len(ids))
        return out.logits[0].float(), out.cache

    def _generate_one(self, prompt: Prompt, max_new_tokens: int, temperature: float, constraint: str | None) -> str:
        """Decode one prompt. Under a grammar, after each token the model picks, the forced continuation is
        drafted and run in the same forward pass; each drafted token is kept only where the model itself would
        write it (`_verify`), and the first one it would not write is replaced by the model's own token. So
        jump-forward saves passes without changing a plan."""
        import xgrammar as xgr

        torch = self.torch
        t0 = time.perf_counter()
        ids = self.encode(prompt)
        matcher = bitmask = step_filter = None
        if constraint is not None:
            grammar, step_filter = self._unpack(constraint)
            matcher = xgr.GrammarMatcher(self._compiled(grammar), terminate_without_stop_token=True)
            bitmask = xgr.allocate_token_bitmask(1, self._vocab)

        def masked(logits):
            if matcher is not None:
                matcher.fill_next_token_bitmask(bitmask)
                xgr.apply_token_bitmask_inplace(logits.unsqueeze(0), bitmask, vocab_size=self._vocab)
                if step_filter is not None:
                    self._filter_logits(logits, bitmask[0], step_filter)
            return logits

        def take(token: int) -> bool:
            """Append a token; True when the answer is complete."""
            out.append(token)
            if matcher is None:
                return finished(self.tok.decode(out, skip_special_tokens=True), self.contract_prefix)
            matcher.accept_token(token)
            if step_filter is not None:
                step_filter.accept(self.token_text(token))
            return matcher.is_terminated()

        out: list[int] = []
        forced = passes = 0
        with torch.no_grad():
            logits, cache, cached = self._prefill(ids, max_new_tokens + MAX_DRAFT)
            length = len(ids)
            t_prefill = time.perf_counter() - t0
            passes += 1
            nxt: int | None = None  # a token already chosen from the logits of a rejected draft position
            while len(out) < max_new_tokens:
                if nxt is None:
                    if matcher is not None and matcher.is_terminated():
                        break
                    nxt = self._pick(masked(logits), temperature)
                if nxt in self.stop_ids or take(nxt):
                    break
                draft = self._draft(matcher, step_filter, out)[: max_new_tokens - len(out)] \
                    if matcher is not None and self.jump_forward else []
                rows, cache = self._forward_all([nxt, *draft], cache)
                passes += 1
                length += 1 + len(draft)
                nxt, done = None, False
                for i, proposal in enumerate(draft):
                    choice = self._verify(masked(rows[i]), proposal, temperature)
                    if choice != proposal:  # the model writes something else here: drop the rest of the draft
                        length -= len(draft) - i
                        # the engine's cache keeps a length, transformers' crops by a negative count
                        cache.crop(length if self.engine is not None else i - len(draft))
                        nxt = choice
                        break
                    forced += 1
                    if take(proposal):
                        done = True
                        break
                if done:
                    break
                logits = rows[-1]
        self.last_stats.append(GenStats(len(out), forced, passes, len(ids), cached, time.perf_counter() - t0,
                                        t_prefill))
        return self.tok.decode(out, skip_special_tokens=True)

    def _prefill_batch(self, encoded: Sequence[list[int]], pad: int):
        """The batch's KV cache, last-position logits, attention mask and positions after the prompts. A prefix
        every prompt shares (the system turn, a task-graph prompt's graph) runs once and is stored once for every row
        (copied to each row where the model's attention cannot read a shared prefix); each row's own tokens follow
        it, padded on their left (the padding sits after the shared prefix)."""
        from transformers import DynamicCache

        from graphthink.planner.batch_cache import BatchCache

        torch = self.torch
        shared = min(shared_prefix(encoded), min(len(e) for e in encoded) - 1)
        cache = DynamicCache() if self.batch_cache == "dynamic" else BatchCache()
        if len(encoded) > 1 and shared >= MIN_SHARED_PREFIX:
            self.model(input_ids=torch.tensor([encoded[0][:shared]]), position_ids=torch.arange(shared)[None],
                       cache=cache, use_cache=True, logits_to_keep=1)
            if self.batch_cache == "shared":
                cache.share_prefix(len(encoded))  # stored once, read once per step by the shared-prefix attention
            else:
                cache.batch_repeat_interleave(len(encoded))
        else:
            shared = 0
        tails = [e[shared:] for e in encoded]
        width = max(len(t) for t in tails)
        ids = torch.tensor([[pad] * (width - len(t)) + t for t in tails])
        mask = torch.tensor([[1] * shared + [0] * (width - len(t)) + [1] * len(t) for t in tails])
        positions = (mask.cumsum(-1) - 1).clamp(min=0)[:, shared:]
        res = self.model(input_ids=ids, attention_mask=mask, position_ids=positions, cache=cache, use_cache=True,
                         logits_to_keep=1)
        return res.cache, res.logits[:, -1].float(), mask, positions

    def _generate_batch(self, prompts: Sequence[Prompt], max_new_tokens: int, temperature: float,
                        constraints: Sequence[str | PlanConstraint | None]) -> list[str]:
        """Decode several prompts in one batched forward pass per token (left padding, one KV cache); each row
        has its own grammar matcher and state-aware filter (or none). Forced tokens are picked by the mask."""
        t0 = time.perf_counter()
        encoded = [self.encode(p) for p in prompts]
        out, _, passes, t_prefill = self.decode_batch(encoded, max_new_tokens, temperature, constraints)
        texts = []
        dt = time.perf_counter() - t0
        n = len(encoded)
        for toks, e in zip(out, encoded, strict=True):
            text = self.tok.decode(toks, skip_special_tokens=True)
            cut = text.find(STOP_TEXT)
            texts.append(text[: cut + len(STOP_TEXT)] if cut >= 0 else text)
            self.last_stats.append(GenStats(len(toks), 0, passes, len(e), 0, dt / n, t_prefill / n))
        return texts

    def decode_batch(self, encoded: Sequence[list[int]], max_new_tokens: int, temperature: float,
                     constraints: Sequence[str | PlanConstraint | None]
                     ) -> tuple[list[list[int]], list[bool], int, float]:
        """The batched decoding loop on token ids: each row's new tokens (the stop token left out), whether the
        row ended (a stop token or a complete answer) before `max_new_tokens`, the forward passes and the
        prefill seconds. With temperature > 0 each token is drawn from the model's distribution under the mask."""
        import xgrammar as xgr

        torch = self.torch
        t0 = time.perf_counter()
        n = len(encoded)
        pad = self.tok.pad_token_id if self.tok.pad_token_id is not None else next(iter(self.stop_ids))
        rows = [self._unpack(c) if c is not None else (None, None) for c in constraints]
        matchers = [xgr.GrammarMatcher(self._compiled(g), terminate_without_stop_token=True) if g else None
                    for g, _ in rows]
        bitmask = xgr.allocate_token_bitmask(n, self._vocab) if any(matchers) else None
        out: list[list[int]] = [[] for _ in range(n)]
        done = [False] * n
        passes = 0
        with torch.no_grad():
            cache, logits, mask, positions = self._prefill_batch(encoded, pad)
            passes = 1
            t_prefill = time.perf_counter() - t0
            live = list(range(n))  # the prompt of each batch row; finished rows leave the batch
            for _ in range(max_new_tokens):
                if bitmask is not None:
                    bitmask.fill_(-1)
                    for slot, i in enumerate(live):
                        if matchers[i] is not None and not done[i]:
                            matchers[i].fill_next_token_bitmask(bitmask, slot)
                    xgr.apply_token_bitmask_inplace(logits, bitmask[: len(live)], vocab_size=self._vocab)
                    for slot, i in enumerate(live):
                        if rows[i][1] is not None and not done[i]:
                            self._filter_logits(logits[slot], bitmask[slot], rows[i][1])
                nxt = [self._pick(logits[slot], temperature) for slot in range(len(live))]
                for t, i in zip(nxt, live, strict=True):
                    if done[i]:
                        continue
                    if t in self.stop_ids:
                        done[i] = True
                        continue
                    out[i].append(t)
                    m, flt = matchers[i], rows[i][1]
                    if m is not None:
                        m.accept_token(t)
                        if flt is not None:
                            flt.accept(self.token_text(t))
                        done[i] = m.is_terminated()
                    elif finished(self.tok.decode(out[i], skip_special_tokens=True), self.contract_prefix):
                        done[i] = True
                if all(done):
                    break
                keep = [slot for slot, i in enumerate(live) if not done[i]]
                if len(keep) <= len(live) * PRUNE_AT:  # drop the finished rows from the cache and the batch
                    idx = torch.tensor(keep)
                    cache.batch_select_indices(idx)
                    mask, positions = mask[idx], positions[idx]
                    nxt, live = [nxt[s] for s in keep], [live[s] for s in keep]
                mask = torch.cat([mask, torch.ones(len(live), 1, dtype=mask.dtype)], dim=1)
                step = torch.tensor([[t if not done[i] else pad] for t, i in zip(nxt, live, strict=True)])
                res = self.model(input_ids=step, attention_mask=mask, position_ids=positions[:, -1:] + 1,
                                 cache=cache, use_cache=True)
                positions = positions[:, -1:] + 1
                cache, logits = res.cache, res.logits[:, -1].float()
                passes += 1
        return out, done, passes, t_prefill

    def score(self, prompt: Prompt, answers: Sequence[str]) -> list[float]:
        """The log-probability the model gives each answer (and the end of its turn) after `prompt`. The prompt
        and the answers' common beginning run once; each answer's own tokens run after them, on the same KV
        cache cut back after each."""
        torch = self.torch
        if not answers:
            return []
        ids = self.encode(prompt)
        targets = self._answer_tokens(answers)
        common = 0  # shared by all, and each keeps a token of its own
        while common < min(map(len, targets)) - 1 and len({t[common] for t in targets}) == 1:
            common += 1

        logp = self._log_probability
        with torch.inference_mode():
            first, cache, _ = self._prefill(ids, common + max(map(len, targets)))
            shared, logits = 0.0, first
            if common:
                rows, cache = self._forward_all(targets[0][:common], cache)
                rows = rows.reshape(common, -1)
                shared = logp(torch.cat([first[None], rows[:-1]]), targets[0][:common])
                logits = rows[-1]
            out = []
            for target in targets:
                own = target[common:]
                rows = logits[None]
                if len(own) > 1:
                    more, cache = self._forward_all(own[:-1], cache)
                    rows = torch.cat([rows, more.reshape(len(own) - 1, -1)])
                    cache.crop(len(ids) + common if self.engine is not None else 1 - len(own))
                out.append(shared + logp(rows, own))
        return out

    def score_each(self, prompt: Prompt, answers: Sequence[str]) -> list[float]:
        """What `score` computes, the plain way: one full forward of prompt + answer + end of turn per answer, no
        cache kept. The reference `score` is checked and benchmarked against."""
        torch = self.torch
        ids = self.encode(prompt)
        with torch.inference_mode():
            return [self._log_probability(self.model(torch.tensor([ids + target])).logits[0, len(ids) - 1:-1], target)
                    for target in self._answer_tokens(answers)]

    def _answer_tokens(self, answers: Sequence[str]) -> list[list[int]]:
        """Each answer's tokens and the end of the assistant's turn (the tokenizer's EOS where it has no im_end)."""
        end = self.tok.convert_tokens_to_ids("<|im_end|>")
        end = end if isinstance(end, int) and end >= 0 else self.tok.eos_token_id
        return [[*self.tok(answer, add_special_tokens=False).input_ids, end] for answer in answers]

    def _log_probability(self, logits, tokens: list[int]) -> float:
        """The summed log-probability of `tokens` under next-token `logits` (one row per token)."""
        torch = self.torch
        rows = torch.log_softmax(logits.float(), -1)
        return float(rows[torch.arange(len(tokens)), torch.tensor(tokens)].sum())

    def generate(self, prompts, max_new_tokens=256, *, temperature=0.0, constraint=None):
        """`constraint`: None, a grammar, a PlanConstraint, or a list of those (one per prompt)."""
        per_row = list(constraint) if isinstance(constraint, list) else [constraint] * len(prompts)
        if len(per_row) != len(prompts):
            raise ValueError("one constraint per prompt is needed when constraint is a list")
        if len(prompts) > 1:
            return self._generate_batch(prompts, max_new_tokens, temperature, per_row)
        return [self._generate_one(p, max_new_tokens, temperature, c) for p, c in zip(prompts, per_row, strict=True)]


def is_local(spec: str | None) -> bool:
    """Whether backend `spec` runs the model in this process (transformers), where `threads` and `dtype` apply."""
    return spec in (None, "transformers")


def make_backend(spec: str | None = None, model: str | None = None, *, threads: int | None = None,
                 dtype: str | None = None) -> Backend:
    """`transformers` (default; `model` a local HF dir or None for the bundled model) or an http(s) base URL.
    `threads` and `dtype` apply to the local backend only (None keeps its default); a server ignores them."""
    if is_local(spec):
        local = {k: v for k, v in (("threads", threads), ("dtype", dtype)) if v is not None}
        return TransformersBackend(model, **local)
    if spec.startswith(("http://", "https://")):
        return OpenAIBackend(spec, model=model or "default")
    raise ValueError(f"unknown backend {spec!r}: use 'transformers' or an http(s):// base URL")
