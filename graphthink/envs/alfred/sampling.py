"""Feasible tasks for a world and hand-written oracle plans per ALFRED task type.

Used by the world's own tests and bench (tests/world, bench/world.py). The datasets of the project
(graphthink/datasets) build their GT plans by search over the domain; this module is the independent
reference: arguments that the world can satisfy, and the plan an ALFRED expert would follow.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from graphthink.envs.alfred.world import AlfredWorld
from graphthink.plan import Step

TASK_TYPES = ("pick_and_place_simple", "pick_two_obj_and_place", "look_at_obj_in_light",
              "pick_clean_then_place_in_recep", "pick_heat_then_place_in_recep", "pick_cool_then_place_in_recep",
              "pick_and_place_with_movable_recep")
_SPEC = {"pick_clean_then_place_in_recep": ("CleanObject", "cleanable", ("SinkBasin", "BathtubBasin")),
         "pick_heat_then_place_in_recep": ("HeatObject", "heatable", ("Microwave",)),
         "pick_cool_then_place_in_recep": ("CoolObject", "coolable", ("Fridge",))}


@dataclass(frozen=True)
class SampledTask:
    task_type: str
    args: dict[str, str]  # task parameters -> types
    plan: tuple[Step, ...]  # the oracle plan (subtasks)


def _s(action: str, *args: str) -> Step:
    return Step(action, tuple(args))


def sample_task(world: AlfredWorld, task_type: str, rng: random.Random, sliced: bool | None = None
                ) -> SampledTask | None:
    """A random feasible instance of `task_type` in `world` with its oracle plan, or None if none fits.
    `sliced=True` asks for a sliced object (knife + SliceObject first); None: sometimes, when possible."""
    cls = world.cls
    counts = world.counts()
    objs = sorted(t for t in counts if t in cls.pickupable)
    recs = sorted({world.type_of(r) for r in world.receptacles})
    movs = sorted(t for t in counts if t in cls.movable)
    knife = next((k for k in ("Knife", "ButterKnife") if k in counts), None)
    knife_home = [r for r in recs if cls.can_contain(r, knife)] if knife else []
    can_slice = [o for o in objs if o in cls.sliceable] if knife_home else []
    want_slice = (rng.random() < 0.3) if sliced is None else sliced
    if want_slice and not can_slice:
        return None

    def subject(pool: list[str]) -> tuple[str, list[Step]]:
        if want_slice:
            base = rng.choice(pool)
            return base + "Sliced", [_s("PickupObject", knife), _s("SliceObject", base),  # type: ignore[arg-type]
                                     _s("PutObject", knife, rng.choice(knife_home))]  # type: ignore[arg-type]
        return rng.choice(pool), []

    def places(o: str, avoid: tuple[str, ...] = ()) -> list[str]:
        return [r for r in recs if cls.can_contain(r, o) and r not in avoid]

    if task_type in ("pick_and_place_simple", "pick_two_obj_and_place"):
        need = 2 if task_type == "pick_two_obj_and_place" and not want_slice else 1
        pool = [o for o in (can_slice if want_slice else objs)
                if counts.get(o, 0) >= need and places(o + ("Sliced" if want_slice else ""))]
        if not pool:
            return None
        o, prefix = subject(pool)
        r = rng.choice(places(o))
        body = [_s("PickupObject", o), _s("PutObject", o, r)] * (2 if task_type == "pick_two_obj_and_place" else 1)
        return SampledTask(task_type, {"o": o, "r": r}, (*prefix, *body))
    if task_type == "look_at_obj_in_light":
        lamps = [d.type for d in world.devices.values() if d.type in cls.toggleable]
        pool = can_slice if want_slice else objs
        if not lamps or not pool:
            return None
        o, prefix = subject(pool)
        s = rng.choice(sorted(set(lamps)))
        return SampledTask(task_type, {"o": o, "s": s}, (*prefix, _s("PickupObject", o), _s("ToggleObject", s)))
    if task_type in _SPEC:
        sub, aff, specs = _SPEC[task_type]
        spec = next((x for x in specs if x in recs), None)
        able = getattr(cls, aff)
        pool = [o for o in (can_slice if want_slice else objs)
                if (o + "Sliced" if want_slice else o) in able and places(o + ("Sliced" if want_slice else ""),
                                                                           (spec or "",))]
        if spec is None or not pool:
            return None
        o, prefix = subject(pool)
        r = rng.choice(places(o, (spec,)))
        return SampledTask(task_type, {"o": o, "r": r},
                           (*prefix, _s("PickupObject", o), _s(sub, o, spec), _s("PutObject", o, r)))
    if task_type == "pick_and_place_with_movable_recep":
        pool = [o for o in (can_slice if want_slice else objs)
                if any(cls.can_contain(m, o + ("Sliced" if want_slice else "")) and places(m) for m in movs)]
        if not pool:
            return None
        o, prefix = subject(pool)
        m = rng.choice([m for m in movs if cls.can_contain(m, o) and places(m)])
        r = rng.choice(places(m))
        return SampledTask(task_type, {"o": o, "m": m, "r": r},
                           (*prefix, _s("PickupObject", o), _s("PutPickObject", o, m), _s("PutObject", m, r)))
    raise KeyError(f"unknown task type '{task_type}'")
