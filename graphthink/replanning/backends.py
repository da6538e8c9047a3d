"""The replanner's text generator: any backend of the planner (graphthink.planner.backends: the local
transformers model — bundled SmolLM2 by default, loaded once per process —, an OpenAI-compatible server, or
the scripted test double), optionally with graph-constrained decoding of the answer.

`revision_grammar` constrains the answer to `KEEP` or `REVISE` followed by a plan contract whose first step
is a task-graph successor of the last executed subtask and whose steps use the scene's objects.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping

from compiler.backends.decoding import plan_grammar
from compiler.ir import Domain
from graphthink.planner.backends import Backend
from graphthink.replanning.prompt import SYSTEM

_NEXT = '", \\"" '
_RULE = re.compile(r"^(?P<name>[\w-]+) ::= (?P<body>.*)$", re.MULTILINE)


def revision_grammar(domain: Domain, env_objects: Mapping[str, Iterable[str]], last: str | None) -> str:
    """A grammar for `KEEP` | `REVISE <think>…</think><answer>{"high_level": [...]}</answer>` where the plan
    continues the task graph after the subtask `last` (None: from a start subtask)."""
    grammar = plan_grammar(domain, env_objects, think="empty")
    rules = {m.group("name"): m.group("body") for m in _RULE.finditer(grammar)}
    root = rules["root"].replace(" plan ", " revision ")
    after = rules.get(f"after_{last}", "") if last else ""
    tail = after.split(" | ", 1)[1] if " | " in after else ""
    start = tail[len(_NEXT):] if tail.startswith(_NEXT) else None  # after_X ::= "" | ", \"" (alternatives)
    revision = f'"\\"" {start}' if start else "plan"
    lines = [f'root ::= "KEEP" | "REVISE " {root}', f"revision ::= {revision}"]
    lines += [line for line in grammar.splitlines() if not line.startswith("root ::=")]
    return "\n".join(lines)


class ReplanGenerator:
    """Adapts a planner backend to the replanner: one chat prompt in, one answer out."""

    def __init__(self, backend: Backend, max_new_tokens: int = 96, constrained: bool = False) -> None:
        self.backend = backend
        self.name = "llm" if backend.name in ("transformers", "openai") else backend.name
        self.max_new_tokens = max_new_tokens
        self.constrained = constrained

    def generate(self, prompt: str, grammar: str | None = None) -> str:
        messages = [{"role": "system", "content": SYSTEM}, {"role": "user", "content": prompt}]
        constraint = grammar if self.constrained else None
        return self.backend.generate([messages], self.max_new_tokens, constraint=constraint)[0]
