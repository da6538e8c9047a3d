"""LLM backends behind one interface: `generate(prompts, max_new_tokens, temperature=..., constraint=...)`.

- TransformersBackend: a local causal LM (graphthink.models), greedy or sampled, with a prompt-prefix KV cache
  (the static part of the planning prompt is computed once) and grammar-constrained decoding with xgrammar,
  jumping forward over forced text (after `"PickupObject(` only obj|mov names can follow; after a full name
  the `)"` is forced) so forced tokens cost one batched forward pass instead of one pass each.
- OpenAIBackend: any OpenAI-compatible chat-completions server (vLLM, llama.cpp, `graphthink serve`), with
  timeouts, retries with backoff and a one-line error when the server is down.
- ScriptedBackend: returns given outputs; for tests only.

A prompt is a string (sent as one user message) or a list of chat messages. `constraint` is an EBNF grammar
(compiler.backends.decoding.plan_grammar); None means unconstrained.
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

Prompt = Union[str, list]  # noqa: UP007 - runtime alias
STOP_TEXT = "</answer>"
CONTRACT_PREFIX = "<think>"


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
                 constraint: str | None = None) -> list[str]: ...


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
        for p in prompts:
            self.prompts.append(p)
            self.constraints.append(constraint)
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
        for p in prompts:
            body = {"model": self.model, "messages": as_messages(p), "max_tokens": max_new_tokens,
                    "temperature": temperature}
            if constraint is not None:
                body[self.grammar_field] = constraint
            reply = self._post(body)
            try:
                out.append(reply["choices"][0]["message"]["content"] or "")
            except (KeyError, IndexError, TypeError) as err:
                raise BackendError(f"{self.base_url}: malformed chat completion (missing {err})") from None
        return out


class TransformersBackend:
    """A local causal LM. Single prompts use an own decoding loop (prefix KV cache, xgrammar masks, jump-forward);
    several unconstrained prompts at once go through batched `model.generate` with left padding."""

    name = "transformers"

    def __init__(self, model: str | None = None, threads: int | None = 1, jump_forward: bool = True,
                 seed: int = 0, grammar_cache: int = 64, contract_prefix: str | None = CONTRACT_PREFIX):
        import torch

        from graphthink.models import load_causal_lm

        self.torch = torch
        self.model, self.tok = load_causal_lm(model, threads=threads)
        self.model_name = model or "smollm2-135m-instruct"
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

    def _forward(self, ids: list[int], cache):
        out = self.model(self.torch.tensor([ids]), cache=cache, use_cache=True)
        return out.logits[0, -1].float(), out.cache

    def _prefill(self, ids: list[int]):
        """Logits after the prompt, reusing the KV cache of the longest common prefix with the last prompt."""
        from transformers import DynamicCache

        n = 0
        for a, b in zip(self._prefix_ids, ids[:-1], strict=False):
            if a != b:
                break
            n += 1
        if n and self._prefix_cache is not None:
            cache = copy.deepcopy(self._prefix_cache)
            if n < len(self._prefix_ids):
                cache.crop(n - len(self._prefix_ids))
        else:
            cache, n = DynamicCache(), 0
        logits, cache = self._forward(ids[n:], cache)
        self._prefix_ids, self._prefix_cache = list(ids), copy.deepcopy(cache)
        return logits, cache, n

    # -- decoding
    def _pick(self, logits, temperature: float) -> int:
        if temperature <= 0:
            return int(self.torch.argmax(logits))
        probs = self.torch.softmax(logits / temperature, dim=-1)
        return int(self.torch.multinomial(probs, 1, generator=self.generator))

    def _generate_one(self, prompt: Prompt, max_new_tokens: int, temperature: float, constraint: str | None) -> str:
        import xgrammar as xgr

        torch = self.torch
        t0 = time.perf_counter()
        ids = self.encode(prompt)
        matcher = bitmask = None
        if constraint is not None:
            matcher = xgr.GrammarMatcher(self._compiled(constraint), terminate_without_stop_token=True)
            bitmask = xgr.allocate_token_bitmask(1, self._vocab)
        out: list[int] = []
        forced = passes = 0
        with torch.no_grad():
            logits, cache, cached = self._prefill(ids)
            t_prefill = time.perf_counter() - t0
            passes += 1
            while len(out) < max_new_tokens:
                if matcher is not None:
                    if matcher.is_terminated():
                        break
                    jump = matcher.find_jump_forward_string() if self.jump_forward else ""
                    if jump:
                        toks = self.tok.encode(jump, add_special_tokens=False)[: max_new_tokens - len(out)]
                        matcher.accept_string(self.tok.decode(toks))
                        out += toks
                        forced += len(toks)
                        if matcher.is_terminated() or len(out) >= max_new_tokens:
                            break
                        logits, cache = self._forward(toks, cache)
                        passes += 1
                        continue
                    matcher.fill_next_token_bitmask(bitmask)
                    xgr.apply_token_bitmask_inplace(logits.unsqueeze(0), bitmask, vocab_size=self._vocab)
                nxt = self._pick(logits, temperature)
                if nxt in self.stop_ids:
                    break
                out.append(nxt)
                if matcher is not None:
                    matcher.accept_token(nxt)
                    if matcher.is_terminated():
                        break
                elif finished(self.tok.decode(out, skip_special_tokens=True), self.contract_prefix):
                    break
                logits, cache = self._forward([nxt], cache)
                passes += 1
        self.last_stats.append(GenStats(len(out), forced, passes, len(ids), cached, time.perf_counter() - t0,
                                        t_prefill))
        return self.tok.decode(out, skip_special_tokens=True)

    def _generate_batch(self, prompts: Sequence[Prompt], max_new_tokens: int, temperature: float) -> list[str]:
        torch = self.torch
        t0 = time.perf_counter()
        encoded = [self.encode(p) for p in prompts]
        width = max(len(e) for e in encoded)
        pad = self.tok.pad_token_id if self.tok.pad_token_id is not None else next(iter(self.stop_ids))
        input_ids = torch.tensor([[pad] * (width - len(e)) + e for e in encoded])
        mask = torch.tensor([[0] * (width - len(e)) + [1] * len(e) for e in encoded])
        kwargs = {"do_sample": temperature > 0, "max_new_tokens": max_new_tokens, "pad_token_id": pad,
                  "eos_token_id": sorted(self.stop_ids)}
        if temperature > 0:
            kwargs["temperature"] = temperature
        with torch.no_grad():
            gen = self.model.generate(input_ids=input_ids, attention_mask=mask,
                                      stopping_criteria=self._criteria(width), **kwargs)
        texts = []
        dt = (time.perf_counter() - t0) / len(prompts)
        for row, e in zip(gen[:, width:], encoded, strict=False):
            toks = [int(t) for t in row if int(t) not in self.stop_ids and int(t) != pad]
            text = self.tok.decode(toks, skip_special_tokens=True)
            cut = text.find(STOP_TEXT)
            texts.append(text[: cut + len(STOP_TEXT)] if cut >= 0 else text)
            self.last_stats.append(GenStats(len(toks), 0, 0, len(e), 0, dt))
        return texts

    def _criteria(self, width: int):
        from transformers import StoppingCriteria, StoppingCriteriaList

        backend = self

        class Contract(StoppingCriteria):
            def __call__(self, input_ids, scores, **kwargs):
                rows = input_ids[:, width:].tolist()
                return backend.torch.tensor([finished(backend.tok.decode(r, skip_special_tokens=True),
                                                      backend.contract_prefix) for r in rows])

        return StoppingCriteriaList([Contract()])

    def generate(self, prompts, max_new_tokens=256, *, temperature=0.0, constraint=None):
        if len(prompts) > 1 and constraint is None:
            return self._generate_batch(prompts, max_new_tokens, temperature)
        return [self._generate_one(p, max_new_tokens, temperature, constraint) for p in prompts]


def make_backend(spec: str | None = None, model: str | None = None, **kwargs) -> Backend:
    """`transformers` (default; `model` a local HF dir or None for the bundled model) or an http(s) base URL."""
    if spec is None or spec == "transformers":
        return TransformersBackend(model, **kwargs)
    if spec.startswith(("http://", "https://")):
        return OpenAIBackend(spec, model=model or "default", **kwargs)
    raise ValueError(f"unknown backend {spec!r}: use 'transformers' or an http(s):// base URL")
