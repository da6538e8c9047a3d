"""Retrieve and rerank: the plan the model writes against the plans of solved training tasks.

Beside the model's own plan, the plans of the `k` training tasks most similar to the instruction (BM25 over the
instructions, one candidate per distinct plan) are candidates, each kept only if it verifies in the task's scene
(node-, edge- and state-level, as the model's plan is). The planner returns the candidate the model finds most
likely after the prompt: the log-probability of the whole answer, end of turn included. A model that knows a
task family but drops one of its idiosyncratic steps (grabbing the mouse to browse) takes a solved task's plan
when it reads that plan as more likely than its own; where the retrieved plans do not fit, it keeps its own.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from itertools import islice

from graphthink.plan import Step, format_answer
from graphthink.planner.prompting import RETRIEVERS, Example, distinct
from graphthink.planner.verify import verify_steps
from gtdomain.ir import Domain


class Reranker:
    """Candidates from `examples` (instruction + plan of solved tasks) and the choice among them by a backend's
    `score` (the log-probability of each answer after a prompt)."""

    def __init__(self, examples: Sequence[Example], k: int = 5, retriever: str = "bm25"):
        if k < 1:
            raise ValueError(f"rerank k must be at least 1, not {k}")
        if not examples:
            raise ValueError("reranking needs solved tasks to retrieve from (none were given)")
        if retriever not in RETRIEVERS:
            raise ValueError(f"unknown retriever {retriever!r}; choose from {', '.join(RETRIEVERS)}")
        self.examples, self.k = list(examples), k
        self.index = RETRIEVERS[retriever](self.examples)

    def candidates(self, domain: Domain, instruction: str, env_objects: Mapping[str, Iterable[str]],
                   extra_state: Iterable[tuple[str, ...]] = ()) -> list[tuple[Step, ...]]:
        """The plans of the `k` most similar distinct solved tasks that verify in this scene, most similar first."""
        extra = tuple(extra_state)
        out = []
        for i in islice(distinct(self.index.ranked(instruction), lambda i: self.examples[i].steps), self.k):
            steps = tuple(Step.parse(s) for s in self.examples[i].steps)
            if all(steps) and verify_steps(domain, steps, env_objects, extra).valid:  # type: ignore[arg-type]
                out.append(steps)
        return out  # type: ignore[return-value]

    def pool(self, own: tuple[Step, ...] | None, domain: Domain, instruction: str,
             env_objects: Mapping[str, Iterable[str]], extra_state: Iterable[tuple[str, ...]] = ()
             ) -> list[tuple[Step, ...]]:
        """What the planner chooses from: the model's own plan (if it has one) first, then the candidates."""
        return ([own] if own else []) + [c for c in self.candidates(domain, instruction, env_objects, extra_state)
                                         if c != own]

    @staticmethod
    def choose(backend, prompt: str, pool: Sequence[tuple[Step, ...]]) -> int:
        """The index of the candidate `backend` finds most likely after `prompt` (the first of equals)."""
        scores = backend.score(prompt, [format_answer(list(c)) for c in pool])
        return max(range(len(pool)), key=lambda i: (scores[i], -i))
