"""Which grounded steps the ALFRED world can carry out: the object affordances behind a plan step.

ALFRED's lists come from alfworld's gen/constants.py (via graphthink.envs.alfred.data.classes()); the novel
skills use AI2-THOR's object metadata flags (ai2thor.allenai.org, "Object Types": breakable,
canFillWithLiquid, dirtyable, cookable, canBeUsedUp), restricted to ALFRED's classes.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

from graphthink.envs.alfred.data import Classes, classes
from graphthink.envs.alfred.thor import THOR_PROPERTIES
from graphthink.envs.alfred.world import KNIVES
from graphthink.plan import Step

SPEC_TARGETS = {"HeatObject": ("Microwave",), "CoolObject": ("Fridge",), "CleanObject": ("SinkBasin", "BathtubBasin"),
                "FillObjectWithLiquid": ("SinkBasin", "BathtubBasin"), "CookObject": ("StoveBurner",),
                "ToggleObject": ("DeskLamp", "FloorLamp"), "ToggleObjectOff": ("DeskLamp", "FloorLamp")}
THROW_TARGETS = ("GarbageCan",)


@dataclass(frozen=True)
class Affordances:
    """`allowed(step)`: the step names objects that can take part in it (type level, ALFRED + AI2-THOR)."""

    cls: Classes

    def allowed(self, step: Step) -> bool:
        a, args, c = step.action, step.args, self.cls
        o = args[0] if args else ""
        prop = THOR_PROPERTIES
        rules = {
            "PickupObject": lambda: o in c.pickupable or o in c.movable,
            "PutObject": lambda: c.can_contain(args[1], o),
            "PutPickObject": lambda: c.can_contain(args[1], o),
            "SliceObject": lambda: o in c.sliceable and (len(args) < 2 or args[1] in KNIVES),
            "HeatObject": lambda: o in c.heatable and args[1] in SPEC_TARGETS[a],
            "CoolObject": lambda: o in c.coolable and args[1] in SPEC_TARGETS[a],
            "CleanObject": lambda: o in c.cleanable and args[1] in SPEC_TARGETS[a],
            "ToggleObject": lambda: o in SPEC_TARGETS[a],
            "ToggleObjectOff": lambda: o in SPEC_TARGETS[a],
            "OpenObject": lambda: o in c.openable,
            "CloseObject": lambda: o in c.openable,
            "GotoLocation": lambda: True,
            "BreakObject": lambda: o in prop["breakable"],
            "FillObjectWithLiquid": lambda: o in prop["canFillWithLiquid"] and args[1] in SPEC_TARGETS[a],
            "EmptyLiquidFromObject": lambda: o in prop["canFillWithLiquid"],
            "ThrowObject": lambda: args[1] in THROW_TARGETS and c.can_contain(args[1], o),
            "DirtyObject": lambda: o in prop["dirtyable"],
            "CookObject": lambda: o in prop["cookable"] and args[1] in SPEC_TARGETS[a],
            "UseUpObject": lambda: o in prop["canBeUsedUp"],
            "DropHandObject": lambda: o in c.pickupable or o in c.movable,
            "PushObject": lambda: o in c.pickupable or o in c.movable,
        }
        rule = rules.get(a)
        return rule is not None and rule()


@cache
def alfred_affordances() -> Affordances:
    return Affordances(classes())
