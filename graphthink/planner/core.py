"""The planner: prompt -> generate (optionally graph-constrained) -> parse -> verify -> feedback -> correct.

`Planner.plan(instruction, env_objects) -> PlanResult`. An output cut off by the token budget while the model
loops (a block of steps written again and again) is closed after the loop's first pass. With verification on, a
plan that fails node-, edge- or state-level verification is sent back with the verifier's feedback; at most
`max_iterations` generations in all (3 by default, as in the paper). The first attempt is kept too (`first`), so
one run measures the planner with and without verification. With a `Reranker`, the plan is then weighed against
the verified plans of the most similar solved tasks by the model's own likelihood (rerank.py).
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace

from graphthink.plan import Step, format_answer, looping_cuts, parse_completion
from graphthink.planner.backends import Backend
from graphthink.planner.constraint import PlanConstraint, StateAwareSteps
from graphthink.planner.prompting import Example, PromptBuilder
from graphthink.planner.rerank import Reranker
from graphthink.planner.verify import Level, PlanError, Verification, verify_completion, verify_steps
from gtdomain.decoding import plan_grammar
from gtdomain.ir import Domain


@dataclass(frozen=True)
class Attempt:
    prompt_chars: int
    output: str
    verification: Verification
    seconds: float
    source: str = "model"  # "retrieved": a solved task's plan the reranker chose over the model's (rerank.py)


@dataclass(frozen=True)
class PlanResult:
    plan: list[Step]
    valid: bool
    errors: list[PlanError]
    iterations: int
    seconds: float
    raw: list[str] = field(default_factory=list)
    attempts: tuple[Attempt, ...] = ()

    @property
    def graph_ok(self) -> bool:
        return bool(self.attempts) and self._chosen().verification.graph_ok

    @property
    def first(self) -> Attempt:
        """The first attempt: the planner's result without verification feedback."""
        return self.attempts[0]

    def _chosen(self) -> Attempt:
        return next(a for a in self.attempts if list(a.verification.steps) == self.plan and
                    list(a.verification.errors) == self.errors)

    def to_json(self) -> dict:
        return {"plan": [s.text() for s in self.plan], "valid": self.valid,
                "errors": [e.to_dict() for e in self.errors], "iterations": self.iterations,
                "seconds": round(self.seconds, 3)}


def _score(v: Verification) -> tuple:
    return (v.valid, v.graph_ok, v.ok(Level.PARSE), -len(v.errors))


class Planner:
    """High-level planner over a compiled domain and an LLM backend."""

    def __init__(self, domain: Domain, backend: Backend, strategy: str = "task_graph", constrained: bool = False,
                 verify: bool = True, max_iterations: int = 3, max_new_tokens: int = 192, temperature: float = 0.0,
                 think: str | None = None, max_steps: int | None = None,
                 examples: Sequence[Example] | None = None, k: int = 3, retriever: str = "bm25",
                 state_aware: bool = False, rerank: Reranker | None = None):
        if max_iterations < 1:
            raise ValueError("max_iterations must be at least 1")
        if rerank is not None and not callable(getattr(backend, "score", None)):
            name = getattr(backend, "name", type(backend).__name__)
            raise ValueError(f"reranking needs a backend that scores answers (transformers), not {name}")
        self.domain, self.backend = domain, backend
        self.prompts = PromptBuilder(domain, strategy, examples, k, retriever=retriever)
        self.strategy, self.verify = strategy, verify
        self.constrained = constrained or state_aware
        self.state_aware = state_aware
        self.max_iterations, self.max_new_tokens, self.temperature = max_iterations, max_new_tokens, temperature
        self.think = think or ("max:200" if strategy == "cot" else "empty")
        self.max_steps = max_steps
        self.rerank = rerank

    def grammar(self, env_objects: Mapping[str, Iterable[str]]) -> str:
        return plan_grammar(self.domain, env_objects, think=self.think, max_steps=self.max_steps)

    def constraint(self, env_objects: Mapping[str, Iterable[str]], extra_state: Iterable[tuple[str, ...]] = ()
                   ) -> PlanConstraint:
        """The decoding constraint for one scene: graph-valid plans, and state-aware steps when asked."""
        oracle = StateAwareSteps(self.domain, env_objects, extra_state) if self.state_aware else None
        return PlanConstraint(self.grammar(env_objects), oracle)

    def _close_loop(self, output: str, env_objects: Mapping[str, Iterable[str]],
                    extra_state: Sequence[tuple[str, ...]]) -> str:
        """An output cut off while looping, closed after the loop's first pass (plan.looping_cuts), at the cut
        that verifies, then the one that leaves nothing held (a `holding` atom of the domain), then the longest;
        any other output as it is."""
        cuts = looping_cuts(output)
        if not cuts:
            return output

        def rank(steps: tuple[Step, ...]) -> tuple[bool, bool, int]:
            v = verify_steps(self.domain, steps, env_objects, extra_state)
            held = v.trace is not None and any(atom[0] == "holding" for atom, _ in v.trace.final.atoms)
            return v.valid, not held, len(steps)

        return format_answer(max(cuts, key=rank))

    def plan(self, instruction: str, env_objects: Mapping[str, Iterable[str]],
             extra_state: Iterable[tuple[str, ...]] = ()) -> PlanResult:
        return self.plan_many([(instruction, env_objects)], extra_state=extra_state)[0]

    def plan_many(self, tasks: Sequence[tuple[str, Mapping[str, Iterable[str]]]], batch_size: int = 1,
                  extra_state: Iterable[tuple[str, ...]] = (),
                  extra_states: Sequence[Iterable[tuple[str, ...]]] | None = None) -> list[PlanResult]:
        """Plan several (instruction, env_objects) tasks; the loop runs in lock-step so that the generations of
        up to `batch_size` tasks share one batched backend call (each with its own constraint). `extra_state`
        holds for every task; `extra_states`, one per task, for that task alone."""
        shared = tuple(extra_state)
        extras = [shared + tuple(e) for e in extra_states] if extra_states is not None else [shared] * len(tasks)
        envs = [{c: list(v) for c, v in env.items()} for _, env in tasks]
        bases = [self.prompts.build(instr, env) for (instr, _), env in zip(tasks, envs, strict=True)]
        constraints = [self.constraint(env, extra) if self.constrained else None
                       for env, extra in zip(envs, extras, strict=True)]
        prompts = list(bases)
        attempts: list[list[Attempt]] = [[] for _ in tasks]
        spent = [0.0] * len(tasks)
        pending = list(range(len(tasks)))
        for _ in range(self.max_iterations if self.verify else 1):
            size = max(1, batch_size)
            for group in (pending[j:j + size] for j in range(0, len(pending), size)):
                t1 = time.perf_counter()
                outputs = self.backend.generate([prompts[i] for i in group], self.max_new_tokens,
                                                temperature=self.temperature,
                                                constraint=[constraints[i] for i in group])
                dt = (time.perf_counter() - t1) / len(group)
                for i, output in zip(group, outputs, strict=True):
                    output = output if isinstance(output, str) else str(output)
                    output = self._close_loop(output, envs[i], extras[i])
                    t2 = time.perf_counter()
                    ver = verify_completion(self.domain, parse_completion(output), envs[i], extras[i])
                    took = dt + time.perf_counter() - t2
                    spent[i] += took
                    attempts[i].append(Attempt(len(prompts[i]), output, ver, took))
                    if not ver.valid:
                        prompts[i] = self.prompts.correct(bases[i], output, ver.feedback())
            pending = [i for i in pending if not attempts[i][-1].verification.valid]
            if not pending:
                break
        results = []
        for i, tries in enumerate(attempts):
            best = max(reversed(tries), key=lambda a: _score(a.verification))
            v = best.verification
            results.append(PlanResult(list(v.steps), v.valid, list(v.errors), len(tries), spent[i],
                                      [a.output for a in tries], tuple(tries)))
        if self.rerank is not None:
            results = [self._reranked(r, bases[i], tasks[i][0], envs[i], extras[i]) for i, r in enumerate(results)]
        return results

    def _reranked(self, result: PlanResult, prompt: str, instruction: str, env_objects: Mapping[str, Iterable[str]],
                  extra_state: Sequence[tuple[str, ...]]) -> PlanResult:
        """`result`, or the retrieved plan the model finds more likely than its own (rerank.py)."""
        assert self.rerank is not None
        t0 = time.perf_counter()
        own = tuple(result.plan) if result.valid else None
        pool = self.rerank.pool(own, self.domain, instruction, env_objects, extra_state)
        best = pool[self.rerank.choose(self.backend, prompt, pool)] if len(pool) > 1 else pool[0] if pool else own
        took = time.perf_counter() - t0
        if best is None or best == own:
            return replace(result, seconds=result.seconds + took)
        ver = verify_steps(self.domain, best, env_objects, extra_state)
        chosen = Attempt(len(prompt), format_answer(list(best)), ver, took, source="retrieved")
        return PlanResult(list(best), ver.valid, list(ver.errors), result.iterations, result.seconds + took,
                          result.raw, (*result.attempts, chosen))
