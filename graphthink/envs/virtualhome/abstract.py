"""Abstract a VirtualHome program into a high-level plan over domains/virtualhome.gt's subtasks.

This gives the task set high-level ground truth (for few-shot examples, GRPO data and the domain-specific
planner): `[WALK] <sink> (1); [GRAB] <cup> (2); [PUTBACK] <cup> (2) <sink> (1)` becomes `PickUp(cup);
Put(cup, sink)` (the subtasks' translations walk to their objects). WALK/RUN/FIND/TURNTO become Walk/TurnTo
only where the next subtask does not already go there. A walk into another room than the agent is in (given
the scene's `rooms` and `start_room`) is kept before a subtask: it says where that subtask's object is (the
chair in the home office). Script actions without a subtask are dropped and reported.
"""

from __future__ import annotations

import re
from collections.abc import Collection, Sequence
from dataclasses import dataclass

from graphthink.envs.virtualhome.resources import identifier
from graphthink.plan import Step

_LINE = re.compile(r"^\[(\w+)\]\s*(.*)$")
_PARAM = re.compile(r"<([^<>]+)>\s*\((\d+)\)")

# script action -> subtask (same arguments)
SUBTASK_OF = {
    "GRAB": "PickUp", "PUTBACK": "Put", "PUTIN": "PutIn", "OPEN": "Open", "CLOSE": "Close",
    "SWITCHON": "SwitchOn", "SWITCHOFF": "SwitchOff", "PLUGIN": "PlugIn", "SIT": "Sit", "LIE": "Lie",
    "STANDUP": "StandUp", "SLEEP": "Sleep", "WATCH": "Watch", "LOOKAT": "LookAt", "READ": "Read",
    "TOUCH": "Touch", "TYPE": "Type", "DRINK": "Drink", "POUR": "Pour", "WASH": "Wash", "RINSE": "Rinse",
    "SCRUB": "Scrub", "PUTON": "PutOn",
}
MOVES = {"WALK", "RUN", "FIND"}
# subtasks whose translation starts by walking to (the last of) these argument positions
WALKS_TO = {"PickUp": 0, "Put": 1, "PutIn": 1, "Open": 0, "Close": 0, "SwitchOn": 0, "SwitchOff": 0, "PlugIn": 0,
            "Sit": 0, "Lie": 0, "Touch": 0, "Type": 0, "Pour": 1, "Wash": 0, "Rinse": 0, "Scrub": 0}
TURNS_TO = {"Watch": 0, "LookAt": 0}


@dataclass(frozen=True)
class Abstraction:
    steps: tuple[Step, ...]
    dropped: tuple[str, ...]  # script actions with no subtask (PUSH, WIPE, ...)
    objects: dict[str, tuple[int, ...]]  # identifier of each class the program touches -> its instances, in order


def parse_line(line: str) -> tuple[str, list[tuple[str, int]]]:
    m = _LINE.match(line.strip())
    if m is None:
        raise ValueError(f"not a VirtualHome script line: {line!r}")
    return m.group(1).upper(), [(identifier(n), int(i)) for n, i in _PARAM.findall(m.group(2))]


def abstract_program(lines: Sequence[str], rooms: Collection[str] = (), start_room: str | None = None) -> Abstraction:
    parsed = [parse_line(ln) for ln in lines]
    objects: dict[str, tuple[int, ...]] = {}
    for _, params in parsed:
        for name, ident in params:
            if ident not in objects.get(name, ()):
                objects[name] = (*objects.get(name, ()), ident)
    core: list[tuple[str, tuple[str, ...]]] = []  # (subtask or move marker, args)
    dropped = []
    for action, params in parsed:
        args = tuple(n for n, _ in params)
        if action in MOVES:
            core.append(("Walk", args))
        elif action == "TURNTO":
            core.append(("TurnTo", args))
        elif action in SUBTASK_OF:
            core.append((SUBTASK_OF[action], args))
        else:
            dropped.append(action)
    steps: list[Step] = []
    room = start_room
    for i, (name, args) in enumerate(core):
        nxt = next((c for c in core[i + 1:] if c[0] not in ("Walk", "TurnTo")), None)
        if name == "Walk" and args and args[0] in rooms:
            entered, room = args[0] != room, args[0]
            if entered and nxt is not None:
                steps.append(Step(name, args))
                continue
        if name == "Walk":
            if nxt is not None and nxt[0] in WALKS_TO and nxt[1][WALKS_TO[nxt[0]]] == args[0]:
                continue
            if i + 1 < len(core) and core[i + 1][0] == "Walk":
                continue  # the last of consecutive moves counts
            if steps and steps[-1] == Step("Walk", args):
                continue
        if name == "TurnTo" and nxt is not None and nxt[0] in TURNS_TO and nxt[1][TURNS_TO[nxt[0]]] == args[0]:
            continue
        steps.append(Step(name, args))
    # a kept room walk right before another walk says nothing more (and Walk -> Walk is no edge)
    steps = [s for i, s in enumerate(steps) if not (s.action == "Walk" and s.args[0] in rooms
                                                    and i + 1 < len(steps) and steps[i + 1].action == "Walk")]
    return Abstraction(tuple(steps), tuple(dropped), objects)
