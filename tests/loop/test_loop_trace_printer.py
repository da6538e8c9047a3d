"""The trace says who made a replanning decision in words, and a spent budget without a 'by'."""

from __future__ import annotations

from io import StringIO

from rich.console import Console

from graphthink.loop import SubtaskRecord
from graphthink.replanning.show import TracePrinter


def _printed(source: str, verdict: str, reason: str) -> str:
    out = StringIO()
    decision = {"verdict": verdict, "source": source, "reason": reason, "plan": ["PutObject(Mug, Sink)"],
                "rejected": []}
    TracePrinter(Console(file=out, width=200, color_system=None)).subtask(
        SubtaskRecord(index=2, step="PickupObject(Mug)", ok=False, actions=[], decision=decision))
    return out.getvalue()


def test_a_spent_budget_reads_as_its_reason():
    text = _printed("budget", "keep", "replan budget spent (3 revisions)")
    assert "KEEP: replan budget spent (3 revisions)" in text and "by budget" not in text


def test_a_revision_names_its_decider_and_the_new_plan():
    text = _printed("llm", "revise", "the mug was not found")
    assert "REVISE (model): the mug was not found" in text and "new plan PutObject(Mug, Sink)" in text
    assert "GIVE UP (rules): no mug in the scene" in _printed("rule", "give_up", "no mug in the scene")
