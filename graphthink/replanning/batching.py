"""Closed-loop episodes that share one batched replanner: the episodes of a chunk run in threads, and a
replanner request waits until every live episode of the chunk waits too (or has finished); then one batched
generation answers them all (graphthink.planner.backends: one forward pass per token for the whole batch).
Chunks are fixed and a batch's requests are ordered by episode, so a run is reproducible."""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import TypeVar

from graphthink.replanning.backends import ReplanGenerator

T = TypeVar("T")


class LockstepBatcher:
    """Collects the requests of `episodes` live episodes and answers them in one `generate_many` call once
    every live episode has a request pending."""

    def __init__(self, generator: ReplanGenerator, episodes: int) -> None:
        self.generator = generator
        self.batch_sizes: list[int] = []
        self._live = episodes
        self._cond = threading.Condition()
        self._pending: dict[int, tuple[str, str | None]] = {}
        self._answers: dict[int, str | BaseException] = {}

    def for_episode(self, index: int) -> EpisodeGenerator:
        return EpisodeGenerator(self, index)

    def ask(self, index: int, prompt: str, grammar: str | None) -> str:
        with self._cond:
            self._pending[index] = (prompt, grammar)
            self._flush_if_ready()
            while index not in self._answers:
                self._cond.wait()
            answer = self._answers.pop(index)
        if isinstance(answer, BaseException):
            raise answer
        return answer

    def finished(self) -> None:
        """An episode ended (or failed): the others no longer wait for its request."""
        with self._cond:
            self._live -= 1
            self._flush_if_ready()

    def _flush_if_ready(self) -> None:
        if not self._pending or len(self._pending) < self._live:
            return
        order = sorted(self._pending)
        requests = [self._pending.pop(i) for i in order]
        try:
            answers: list[str | BaseException] = list(
                self.generator.generate_many([p for p, _ in requests], [g for _, g in requests]))
        except Exception as exc:  # every waiting episode re-raises the generator's error
            answers = [exc] * len(order)
        self._answers.update(zip(order, answers, strict=True))
        self.batch_sizes.append(len(order))
        self._cond.notify_all()


@dataclass(frozen=True)
class EpisodeGenerator:
    """One episode's view of a LockstepBatcher, with the replanner's generator interface."""

    batcher: LockstepBatcher
    index: int

    @property
    def name(self) -> str:
        return self.batcher.generator.name

    @property
    def constrained(self) -> bool:
        return self.batcher.generator.constrained

    def generate(self, prompt: str, grammar: str | None = None) -> str:
        return self.batcher.ask(self.index, prompt, grammar)


def run_lockstep(jobs: Sequence[Callable[[EpisodeGenerator], T]], generator: ReplanGenerator, batch_size: int,
                 on_done: Callable[[], None] | None = None) -> list[T]:
    """Run `jobs` (each an episode, given its generator) in chunks of `batch_size` threads that share batched
    generations; results in the order of `jobs`; the first job's error is raised."""
    if batch_size < 1:
        raise ValueError(f"batch_size must be at least 1, not {batch_size}")
    results: list[T] = []
    for start in range(0, len(jobs), batch_size):
        chunk = range(start, min(start + batch_size, len(jobs)))
        batcher = LockstepBatcher(generator, len(chunk))

        def work(i: int, batcher: LockstepBatcher = batcher) -> T:
            try:
                return jobs[i](batcher.for_episode(i))
            finally:
                batcher.finished()

        with ThreadPoolExecutor(len(chunk)) as pool:
            for result in pool.map(work, chunk):
                results.append(result)
                if on_done is not None:
                    on_done()
    return results
