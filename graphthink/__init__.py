"""GraphThink runtime: task-graph planning, verification, GRPO training, execution and evaluation."""

from graphthink.domain import load_domain
from graphthink.plan import Step, format_answer, parse_completion

__all__ = ["Step", "format_answer", "load_domain", "parse_completion"]
