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


def length_groups(lengths: Sequence[int], slack: float) -> list[list[int]]:
    """Indices grouped by length, shortest first: each group's longest is at most `slack` times its shortest."""
    groups: list[list[int]] = []
    for i in sorted(range(len(lengths)), key=lambda i: (lengths[i], i)):
        if groups and lengths[i] <= slack * lengths[groups[-1][0]]:
            groups[-1].append(i)
        else:
            groups.append([i])
    return groups


class ReplanGenerator:
    """Adapts a planner backend to the replanner: one chat prompt in, one answer out.

    Replanner prompts share little beyond the system turn and differ in length with the scene graph (about 220 to
    610 tokens on valid_unseen), and a batched generation pads every prompt to the longest. So `generate_many`
    sends prompts of similar length together: one backend call per group whose longest prompt (in characters) is
    at most `length_slack` times its shortest (None: one call for all)."""

    def __init__(self, backend: Backend, max_new_tokens: int = 192, constrained: bool = False,
                 length_slack: float | None = 1.2) -> None:
        if length_slack is not None and length_slack < 1:
            raise ValueError(f"length_slack must be at least 1 (or None), not {length_slack}")
        self.backend = backend
        self.name = "llm" if backend.name in ("transformers", "openai") else backend.name
        self.max_new_tokens = max_new_tokens
        self.constrained = constrained
        self.length_slack = length_slack

    def generate(self, prompt: str, grammar: str | None = None) -> str:
        return self.generate_many([prompt], [grammar])[0]

    def generate_many(self, prompts: Sequence[str], grammars: Sequence[str | None]) -> list[str]:
        """One answer per prompt, in order: one backend call per group of prompts of similar length."""
        messages = [replan_messages(p) for p in prompts]
        groups = (length_groups([len(p) for p in prompts], self.length_slack) if self.length_slack is not None
                  else [list(range(len(prompts)))])
        answers: list[str] = [""] * len(prompts)
        for group in groups:
            constraint = [grammars[i] for i in group] if self.constrained else None
            outputs = self.backend.generate([messages[i] for i in group], self.max_new_tokens, constraint=constraint)
            for i, out in zip(group, outputs, strict=True):
                answers[i] = out
        return answers
