"""Replanning triggers, the replanner's answer format and its decisions (each one logged).

The replanner answers `KEEP` or `REVISE` followed by the new remaining plan in the plan contract:
`REVISE <think>…</think><answer>{"high_level": [...]}</answer>`. Parsing is total: any text yields a
verdict ("keep", "revise" or "" when unreadable) and the parsed steps, or the reason it is unusable.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from graphthink.plan import Step, parse_completion

LOW_LEVEL_ERROR = "low_level_error"
SUBTASK_DONE = "subtask_done"
_VERDICT = re.compile(r"\b(KEEP|REVISE)\b", re.IGNORECASE)


@dataclass(frozen=True)
class Trigger:
    """An event that calls the replanner. `index`: position of `subtask` in the current plan; for a
    low-level error, `error` is the world's error kind and `target` the object type that failed."""

    kind: str
    index: int
    subtask: Step
    feedback: str
    error: str = ""
    target: str = ""

    @property
    def resume(self) -> int:
        """Where a revised remaining plan starts: the failed subtask, or the one after the completed one."""
        return self.index if self.kind == LOW_LEVEL_ERROR else self.index + 1

    def to_json(self) -> dict:
        return {"kind": self.kind, "index": self.index, "subtask": self.subtask.text(), "feedback": self.feedback,
                "error": self.error, "target": self.target}


@dataclass(frozen=True)
class ParsedVerdict:
    verdict: str  # "keep" | "revise" | ""
    steps: tuple[Step, ...] = ()
    error: str = ""


def parse_verdict(text: str) -> ParsedVerdict:
    m = _VERDICT.search(text or "")
    if m is None:
        return ParsedVerdict("", error="no KEEP/REVISE verdict")
    verdict = m.group(1).lower()
    if verdict == "keep":
        return ParsedVerdict("keep")
    parsed = parse_completion(text[m.end():].strip())
    if not parsed.json_ok or parsed.bad_steps or not parsed.steps:
        return ParsedVerdict("revise", error=f"REVISE without a usable plan: {parsed.detail or 'no steps'}")
    return ParsedVerdict("revise", parsed.steps)


@dataclass(frozen=True)
class Decision:
    """What the replanner decided. `source`: llm | rule | scripted | budget (who made the call);
    `plan`: the remaining plan to execute from the trigger's subtask on (for "keep": unchanged)."""

    verdict: str
    source: str
    plan: tuple[Step, ...]
    reason: str
    trigger: Trigger
    raw: str = ""
    rejected: tuple[str, ...] = field(default=())  # why earlier candidates (the LLM's answer) were not used
    prompt: str = ""  # the replanner prompt of this trigger (what the model reads; not in the trace JSON)

    def to_json(self) -> dict:
        return {"verdict": self.verdict, "source": self.source, "plan": [s.text() for s in self.plan],
                "reason": self.reason, "trigger": self.trigger.to_json(), "raw": self.raw[:2000],
                "rejected": list(self.rejected)}
