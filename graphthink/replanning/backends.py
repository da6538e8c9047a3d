"""The replanner's text generator: any backend of the planner (graphthink.planner.backends: the local
transformers model — bundled SmolLM2 by default, loaded once per process —, an OpenAI-compatible server, or
the scripted test double), optionally with graph-constrained decoding of the answer.

`revision_grammar` constrains the answer to `KEEP` or `REVISE` followed by a plan contract whose first step
is a task-graph successor of the last executed subtask and whose steps use the scene's objects.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

from graphthink.planner.backends import Backend
from graphthink.replanning.prompt import replan_messages
from gtdomain.decoding import ebnf, plan_rules
from gtdomain.ir import Domain


def revision_grammar(domain: Domain, env_objects: Mapping[str, Iterable[str]], last: str | None) -> str:
    """A grammar for `KEEP` | `REVISE <think>…</think><answer>{"high_level": [...]}</answer>` where the plan
    continues the task graph after the subtask `last` (None: from a start subtask)."""
    rules = plan_rules(domain, env_objects, think="empty", after=last)
    root = {"root": f'"KEEP" | "REVISE " {rules.pop("root")}', "plan": rules.pop("plan")}
    return ebnf(root | rules)


class ReplanGenerator:
    """Adapts a planner backend to the replanner: one chat prompt in, one answer out."""

    def __init__(self, backend: Backend, max_new_tokens: int = 192, constrained: bool = False) -> None:
        self.backend = backend
        self.name = "llm" if backend.name in ("transformers", "openai") else backend.name
        self.max_new_tokens = max_new_tokens
        self.constrained = constrained

    def generate(self, prompt: str, grammar: str | None = None) -> str:
        return self.generate_many([prompt], [grammar])[0]

    def generate_many(self, prompts: Sequence[str], grammars: Sequence[str | None]) -> list[str]:
        """One answer per prompt, in one (batched) backend call."""
        messages = [replan_messages(p) for p in prompts]
        constraint = list(grammars) if self.constrained else None
        return self.backend.generate(messages, self.max_new_tokens, constraint=constraint)
