"""The planner: prompt -> generate (optionally graph-constrained) -> parse -> verify -> feedback -> correct.

`Planner.plan(instruction, env_objects) -> PlanResult`. With verification on, a plan that fails node-, edge- or
state-level verification is sent back with the verifier's feedback; at most `max_iterations` generations in all
(3 by default, as in the paper). The first attempt is kept too (`first`), so one run measures the planner with
and without verification.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

from compiler.backends.decoding import plan_grammar
from compiler.ir import Domain
from graphthink.plan import Step, parse_completion
from graphthink.planner.backends import Backend
from graphthink.planner.prompting import Example, PromptBuilder
from graphthink.planner.verify import PlanError, Verification, verify_completion


@dataclass(frozen=True)
class Attempt:
    prompt_chars: int
    output: str
    verification: Verification
    seconds: float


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
    return (v.valid, v.graph_ok, v.parse_ok, -len(v.errors))


class Planner:
    """High-level planner over a compiled domain and an LLM backend."""

    def __init__(self, domain: Domain, backend: Backend, strategy: str = "task_graph", constrained: bool = False,
                 verify: bool = True, max_iterations: int = 3, max_new_tokens: int = 192, temperature: float = 0.0,
                 think: str | None = None, max_steps: int = 16, examples: Sequence[Example] | None = None, k: int = 3):
        if max_iterations < 1:
            raise ValueError("max_iterations must be at least 1")
        self.domain, self.backend = domain, backend
        self.prompts = PromptBuilder(domain, strategy, examples, k)
        self.strategy, self.constrained, self.verify = strategy, constrained, verify
        self.max_iterations, self.max_new_tokens, self.temperature = max_iterations, max_new_tokens, temperature
        self.think = think or ("max:400" if strategy == "cot" else "empty")
        self.max_steps = max_steps

    def grammar(self, env_objects: Mapping[str, Iterable[str]]) -> str:
        return plan_grammar(self.domain, env_objects, think=self.think, max_steps=self.max_steps)

    def plan(self, instruction: str, env_objects: Mapping[str, Iterable[str]],
             extra_state: Iterable[tuple[str, ...]] = ()) -> PlanResult:
        t0 = time.perf_counter()
        env = {c: list(v) for c, v in env_objects.items()}
        extra = tuple(extra_state)
        base = self.prompts.build(instruction, env)
        constraint = self.grammar(env) if self.constrained else None
        prompt = base
        attempts: list[Attempt] = []
        for _ in range(self.max_iterations if self.verify else 1):
            t1 = time.perf_counter()
            output = self.backend.generate([prompt], self.max_new_tokens, temperature=self.temperature,
                                           constraint=constraint)[0]
            output = output if isinstance(output, str) else str(output)
            ver = verify_completion(self.domain, parse_completion(output), env, extra)
            attempts.append(Attempt(len(prompt), output, ver, time.perf_counter() - t1))
            if ver.valid:
                break
            prompt = self.prompts.correct(base, output, ver.feedback())
        best = max(reversed(attempts), key=lambda a: _score(a.verification))
        return PlanResult(list(best.verification.steps), best.verification.valid, list(best.verification.errors),
                          len(attempts), time.perf_counter() - t0, [a.output for a in attempts], tuple(attempts))
