"""Concurrent requests grouped into one generation call.

Requests wait in a bounded queue. One worker takes the oldest, then for up to `window_s` gathers others that
can share its generation call (no grammar, same max_tokens and temperature: the backend then decodes them as
one padded batch), at most `max_batch`; constrained requests run alone. The model runs on one thread outside
the event loop, so the server keeps accepting, validating and answering while it generates. A request whose
client gave up (timeout) before its batch started is dropped, not generated.
"""

from __future__ import annotations

import asyncio
import collections
import re
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

_CPP_PREFIX = re.compile(r"\[[\d:.]+\]\s+\S+\.(?:cc|cpp|h|hpp):\d+:\s*")


class Busy(RuntimeError):
    """The queue is full: answer 503 and let the client retry."""


class PromptTooLong(ValueError):
    """The prompt has more tokens than the server takes."""


class GrammarError(ValueError):
    """The request's grammar does not compile (message: one line, no C++ source paths)."""


@dataclass(frozen=True)
class Completion:
    text: str
    prompt_tokens: int
    completion_tokens: int


@dataclass(frozen=True)
class Job:
    messages: tuple[dict, ...]
    max_tokens: int
    temperature: float
    grammar: str | None
    future: asyncio.Future = field(compare=False)

    def key(self) -> tuple | None:
        return None if self.grammar is not None else (self.max_tokens, self.temperature)


def clean_error(err: Exception) -> str:
    text = " ".join(str(err).split())
    return _CPP_PREFIX.sub("", text)[:300]


class Batcher:
    def __init__(self, backend, max_batch: int = 8, window_s: float = 0.02, max_pending: int = 256,
                 max_prompt_tokens: int = 4096):
        self.backend, self.max_batch, self.window_s = backend, max_batch, window_s
        self.max_prompt_tokens = max_prompt_tokens
        self.queue: asyncio.Queue[Job] = asyncio.Queue(maxsize=max_pending)
        self._carry: collections.deque[Job] = collections.deque()
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="generate")
        self._lock = threading.Lock()
        self._task: asyncio.Task | None = None
        self.calls = 0  # generation calls made (for /health and the load test)
        self.largest = 0  # the largest batch decoded in one call

    def start(self) -> None:
        self._task = asyncio.get_running_loop().create_task(self._run())

    async def stop(self) -> None:
        if self._task is not None:
            self._task.cancel()
        self._pool.shutdown(wait=False, cancel_futures=True)

    def pending(self) -> int:
        return self.queue.qsize() + len(self._carry)

    async def submit(self, messages: list[dict], max_tokens: int, temperature: float, grammar: str | None,
                     timeout_s: float) -> Completion:
        fut = asyncio.get_running_loop().create_future()
        try:
            self.queue.put_nowait(Job(tuple(messages), max_tokens, temperature, grammar, fut))
        except asyncio.QueueFull:
            raise Busy(f"{self.pending()} requests are waiting; retry later") from None
        return await asyncio.wait_for(fut, timeout_s)

    async def _next(self, timeout: float | None) -> Job | None:
        if self._carry:
            return self._carry.popleft()
        try:
            return self.queue.get_nowait()
        except asyncio.QueueEmpty:
            pass
        if timeout is None:
            return await self.queue.get()
        if timeout <= 0:
            return None
        try:
            return await asyncio.wait_for(self.queue.get(), timeout)
        except asyncio.TimeoutError:
            return None

    async def _collect(self) -> list[Job]:
        first = await self._next(None)
        batch = [first]
        if first.key() is None:
            return batch
        loop = asyncio.get_running_loop()
        deadline, skipped = loop.time() + self.window_s, []
        while len(batch) < self.max_batch:
            job = await self._next(deadline - loop.time())
            if job is None:
                break
            (batch if job.key() == first.key() else skipped).append(job)
        self._carry.extend(skipped)
        return batch

    async def _run(self) -> None:
        loop = asyncio.get_running_loop()
        while True:
            batch = [j for j in await self._collect() if not j.future.done()]
            if not batch:
                continue
            try:
                results = await loop.run_in_executor(self._pool, self._generate, batch)
            except Exception as err:  # one failed call fails its batch, never the server
                for job in batch:
                    if not job.future.done():
                        job.future.set_exception(err)
                continue
            for job, result in zip(batch, results, strict=True):
                if job.future.done():
                    continue
                if isinstance(result, Exception):
                    job.future.set_exception(result)
                else:
                    job.future.set_result(result)

    def _too_long(self, job: Job) -> PromptTooLong | None:
        encode = getattr(self.backend, "encode", None)
        n = len(encode(list(job.messages))) if encode is not None else 0
        if n > self.max_prompt_tokens:
            return PromptTooLong(f"the prompt is {n} tokens; the limit is {self.max_prompt_tokens}")
        return None

    def _generate(self, batch: list[Job]) -> list[Completion | Exception]:
        with self._lock:  # the tokenizer and the model are used from this one thread only
            checked = [self._too_long(j) for j in batch]
            run = [j for j, bad in zip(batch, checked, strict=True) if bad is None]
            done = iter(self._call(run) if run else [])
            return [bad if bad is not None else next(done) for bad in checked]

    def _call(self, batch: list[Job]) -> list[Completion]:
        first = batch[0]
        stats = getattr(self.backend, "last_stats", None)
        if stats is not None:
            stats.clear()  # one call's stats at a time: never grows while serving
        try:
            texts = self.backend.generate([list(j.messages) for j in batch], first.max_tokens,
                                          temperature=first.temperature, constraint=first.grammar)
        except (RuntimeError, ValueError) as err:
            if first.grammar is not None:
                raise GrammarError(f"the grammar cannot be used: {clean_error(err)}") from None
            raise
        rows = list(getattr(self.backend, "last_stats", []) or [])
        self.calls += 1
        self.largest = max(self.largest, len(batch))
        out = []
        for i, text in enumerate(texts):
            s = rows[i] if i < len(rows) else None
            out.append(Completion(text, s.prompt_tokens if s else 0, s.new_tokens if s else 0))
        return out
