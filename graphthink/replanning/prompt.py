"""The replanner prompt (paper 3.3): original plan, current subtask, feedback, scene graph, goal; and the chat
messages it is sent as (one code path for inference and for training the replanner)."""

from __future__ import annotations

from collections.abc import Sequence

from graphthink.plan import Step
from graphthink.replanning.decision import LOW_LEVEL_ERROR, Trigger
from gtdomain.ir import Domain

SYSTEM = ("You are the replanner of a household robot. You check whether the current plan still reaches the goal "
          "in the scene the robot observed, and answer KEEP or REVISE.")


def _steps(steps: Sequence[Step]) -> str:
    return "[" + ", ".join(s.text() for s in steps) + "]" if steps else "[]"


def replan_prompt(domain: Domain, instruction: str, original: Sequence[Step], plan: Sequence[Step],
                  trigger: Trigger, scene: Sequence[str]) -> str:
    done, rest = plan[:trigger.resume], plan[trigger.resume:]
    event = "low-level error" if trigger.kind == LOW_LEVEL_ERROR else "subtask completed"
    last = done[-1].action if done else None
    allowed = domain.successors.get(last, ()) if last else domain.start_subtasks
    lines = [
        f"Goal: {instruction}",
        f"Original plan: {_steps(original)}",
        f"Done: {_steps(done)}",
        f"Current subtask: {trigger.subtask.text()} ({event})",
        f"Feedback: {trigger.feedback}",
        "Scene graph:",
        *(f"  {line}" for line in scene or ["(empty)"]),
        f"Remaining plan: {_steps(rest)}",
        f"Subtasks allowed next (task graph): {', '.join(allowed)}",
        "Answer KEEP if the remaining plan is right. Otherwise answer REVISE, then "
        '<think>why</think><answer>{"high_level": ["Action(Arg, ...)", ...]}</answer> with the new remaining plan.',
    ]
    return "\n".join(lines)


def replan_messages(prompt: str) -> list[dict[str, str]]:
    """The chat turns the replanner's model sees for `prompt` (the system role, then the prompt)."""
    return [{"role": "system", "content": SYSTEM}, {"role": "user", "content": prompt}]
