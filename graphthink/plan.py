"""The planner's output contract: `<think>…</think><answer>{"high_level": [...]}</answer>`.

A step is written `Action(Arg1, Arg2)`, e.g. `PutObject(Knife, SinkBasin)`. Parsing is total: any text
(empty, truncated, 100 kB) yields a ParsedCompletion with a classified error instead of raising.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field

MAX_COMPLETION_CHARS = 20_000

_XML = re.compile(r"^\s*<think>(?P<think>.*?)</think>\s*<answer>(?P<answer>.*?)</answer>\s*$", re.DOTALL)
_ANSWER = re.compile(r"<answer>(?P<answer>.*?)</answer>", re.DOTALL)
_STEP = re.compile(r"^\s*(?P<action>[A-Za-z_]\w*)\s*\((?P<args>[^()]*)\)\s*$")
_CUT_LIST = re.compile(r'<answer>\s*\{\s*"high_level"\s*:\s*\[(?P<items>[^\]]*)\Z', re.DOTALL)
_QUOTED = re.compile(r'"([^"\\]*)"')
LOOP_COPIES = 3  # a block written this many times in a row is a loop
LOOP_BLOCK = 6  # the longest block looked for


@dataclass(frozen=True)
class Step:
    action: str
    args: tuple[str, ...] = ()

    def text(self) -> str:
        return f"{self.action}({', '.join(self.args)})"

    @classmethod
    def parse(cls, text: str) -> Step | None:
        m = _STEP.match(text)
        if m is None:
            return None
        args = tuple(a.strip() for a in m.group("args").split(",") if a.strip())
        return cls(m.group("action"), args)


@dataclass(frozen=True)
class ParsedCompletion:
    """What a completion contains. `error` is "" or one of: empty, too_long, xml, json, key, step."""

    xml_ok: bool
    json_ok: bool
    steps: tuple[Step, ...] = ()
    think: str = ""
    error: str = ""
    detail: str = ""
    bad_steps: tuple[str, ...] = field(default=())

    @property
    def ok(self) -> bool:
        return self.xml_ok and self.json_ok and not self.bad_steps


def _step_from(item: object) -> Step | None:
    if isinstance(item, str):
        return Step.parse(item)
    if isinstance(item, list) and item and isinstance(item[0], str):
        rest = item[1:]
        if len(rest) == 1 and isinstance(rest[0], list):
            rest = rest[0]
        if all(isinstance(a, str) for a in rest):
            return Step(item[0], tuple(rest))
    if isinstance(item, dict) and isinstance(item.get("action"), str):
        args = item.get("args", [])
        if isinstance(args, list) and all(isinstance(a, str) for a in args):
            return Step(item["action"], tuple(args))
    return None


def parse_answer_json(answer: str) -> tuple[bool, tuple[Step, ...], tuple[str, ...], str]:
    """(json_ok, steps, unparsable step texts, detail) for the text inside <answer>."""
    try:
        data = json.loads(answer)
    except (json.JSONDecodeError, RecursionError) as err:
        return False, (), (), f"answer is not valid JSON: {getattr(err, 'msg', 'too deeply nested')}"
    if not isinstance(data, dict) or "high_level" not in data:
        return False, (), (), 'answer JSON must be an object with the key "high_level"'
    items = data["high_level"]
    if not isinstance(items, list):
        return False, (), (), '"high_level" must be a list of steps'
    steps, bad = [], []
    for item in items:
        step = _step_from(item)
        if step is None:
            bad.append(json.dumps(item)[:80])
        else:
            steps.append(step)
    return True, tuple(steps), tuple(bad), ""


def parse_completion(text: str | list | dict) -> ParsedCompletion:
    """Parse a plain or conversational completion into steps, classifying whatever goes wrong."""
    text = completion_text(text)
    if not text.strip():
        return ParsedCompletion(False, False, error="empty", detail="the output is empty")
    if len(text) > MAX_COMPLETION_CHARS:
        text = text[:MAX_COMPLETION_CHARS]
        m = _ANSWER.search(text)
        if m is None:
            return ParsedCompletion(False, False, error="too_long",
                                    detail=f"output exceeds {MAX_COMPLETION_CHARS} characters without an answer")
    m = _XML.match(text)
    if m is None:
        loose = _ANSWER.search(text)
        if loose is None:
            return ParsedCompletion(False, False, error="xml",
                                    detail="expected <think>...</think><answer>...</answer>")
        ok, steps, bad, detail = parse_answer_json(loose.group("answer").strip())
        return ParsedCompletion(False, ok, steps, error="xml",
                                detail="the output must be exactly <think>...</think><answer>...</answer>",
                                bad_steps=bad)
    ok, steps, bad, detail = parse_answer_json(m.group("answer").strip())
    error = "" if ok else ("key" if "high_level" in detail else "json")
    if ok and bad:
        error, detail = "step", "steps must be written Action(Arg, ...): " + "; ".join(bad[:3])
    return ParsedCompletion(True, ok, steps, m.group("think").strip(), error, detail, bad)


def completion_text(completion: str | list | dict) -> str:
    """TRL passes plain strings or conversational lists of {"role", "content"} messages."""
    if isinstance(completion, str):
        return completion
    if isinstance(completion, dict):
        return str(completion.get("content", ""))
    if isinstance(completion, list):
        return "".join(str(m.get("content", "")) if isinstance(m, dict) else str(m) for m in completion)
    return str(completion)


def loop_start(steps: tuple[Step, ...] | list[Step], copies: int = LOOP_COPIES,
               longest: int = LOOP_BLOCK) -> tuple[int, int] | None:
    """(i, L) of the first loop: the smallest i such that a block steps[i:i+L] (L <= `longest`) is written
    `copies` times in a row from i; None when the steps hold no such loop."""
    for i in range(len(steps)):
        for size in range(1, longest + 1):
            if i + copies * size > len(steps):
                break
            block = steps[i:i + size]
            if all(steps[i + k * size:i + (k + 1) * size] == block for k in range(1, copies)):
                return i, size
    return None


def looping_cuts(text: str) -> list[tuple[Step, ...]]:
    """For a completion cut off by the token budget inside its plan list while looping (a block of steps written
    LOOP_COPIES times in a row or more), the plans that end the loop after its first pass: the steps before the
    loop and one to L of its steps (where a pass starts is not written down: the plan's last step may be the
    loop's first). Empty for any other text. The complete quoted steps before the cut are read, up to the first
    one that does not parse."""
    m = _CUT_LIST.search(completion_text(text))
    if m is None:
        return []
    steps: list[Step] = []
    for item in _QUOTED.findall(m.group("items")):
        step = Step.parse(item)
        if step is None:
            break
        steps.append(step)
    loop = loop_start(steps)
    if loop is None:
        return []
    i, size = loop
    return [tuple(steps[:i + k]) for k in range(1, size + 1)]


def format_answer(steps: list[Step] | tuple[Step, ...], think: str = "") -> str:
    """The canonical completion for a plan (used for few-shot examples and SFT-style targets)."""
    body = json.dumps({"high_level": [s.text() for s in steps]})
    return f"<think>{think}</think><answer>{body}</answer>"
