"""Rewrite a GT plan over virtualhome.gt subtasks into the cross-domain layer's (ALFRED's) subtasks.

The result measures the translation layer alone (an upper bound for the cross-domain planner): can ALFRED's
subtasks, mapped through `translate virtualhome` and the name map, express and execute the task?
`Put(clothes, washing_machine)` becomes the new node PutInWashingMachine, `SwitchOn(washing_machine)`
RunWashingMachine (Close(washing_machine) is then part of it), other steps their ALFRED counterparts.
"""

from __future__ import annotations

from collections.abc import Sequence

from graphthink.envs.virtualhome.scene import Naming
from graphthink.plan import Step
from gtdomain.ir import Domain

SUBTASK = {"Walk": "GotoLocation", "PickUp": "PickupObject", "Put": "PutObject", "PutIn": "PutObject",
           "Open": "OpenObject", "Close": "CloseObject", "SwitchOn": "ToggleObject", "SwitchOff": "ToggleObjectOff",
           "Sit": "SitOn", "Lie": "LieOn", "Watch": "WatchObject", "Drink": "DrinkFrom", "Touch": "TouchObject",
           "Wash": "CleanObject", "Rinse": "CleanObject", "Scrub": "CleanObject"}
WASHER = "washing_machine"


def to_cross_domain(domain: Domain, steps: Sequence[Step]) -> tuple[list[Step], list[str]]:
    """(plan in `domain`'s subtasks, what could not be carried over)."""
    naming = Naming(domain)
    out: list[Step] = []
    lost: list[str] = []
    for step in steps:
        name = SUBTASK.get(step.action)
        args = tuple(naming.plan_name(a) or "" for a in step.args)
        if step.action == "Put" and step.args[1:] == (WASHER,):
            name, args = "PutInWashingMachine", args[:1]
        elif step.action == "SwitchOn" and step.args == (WASHER,):
            name, args = "RunWashingMachine", ()
        elif step.action == "Close" and step.args == (WASHER,):
            continue  # RunWashingMachine closes it
        elif step.action in ("Wash", "Rinse", "Scrub"):
            args = args[:1]
        if name is None or name not in domain.subtask_by_name or not all(args):
            lost.append(step.text())
            continue
        out.append(Step(name, args))
    return out, lost
