"""ALFRED data read as data: class lists (domains/data/alfred_classes.json) and alfworld's floor-plan layouts.

A floor plan's static part (receptacle instances, their standing poses, locations, distances) is built once
and cached; `AlfredWorld.from_floor_plan` only adds the seeded object placement on top of it.
"""

from __future__ import annotations

import importlib.util
import json
import random
import zlib
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from graphthink.domain import resource

CLASSES_JSON = resource("domains/data/alfred_classes.json")
GRID = 0.25  # metres per MoveAhead in AI2-THOR
_TYPE_ALIASES = {"Sink": "SinkBasin", "Bathtub": "BathtubBasin"}
_APPLIANCES = ("StoveBurner", "CoffeeMachine", "Toaster")
_LAMP_HOSTS = ("Desk", "SideTable", "Dresser", "Nightstand", "CoffeeTable")
SLICES_PER_OBJECT = 3


@dataclass(frozen=True)
class Classes:
    """ALFRED's class lists and affordances (alfworld gen/constants.py, extracted)."""

    pickupable: frozenset[str]
    movable: frozenset[str]
    receptacles: frozenset[str]
    openable: frozenset[str]
    heatable: frozenset[str]
    coolable: frozenset[str]
    cleanable: frozenset[str]
    toggleable: frozenset[str]
    sliceable: frozenset[str]
    contains: dict[str, frozenset[str]]  # receptacle type -> object types it may hold
    train_scenes: tuple[int, ...]
    test_scenes: tuple[int, ...]

    def can_contain(self, receptacle_type: str, object_type: str) -> bool:
        return object_type in self.contains.get(receptacle_type, ())

    def hosts_of(self, object_type: str) -> frozenset[str]:
        return frozenset(r for r, objs in self.contains.items() if object_type in objs)


@cache
def classes() -> Classes:
    d = json.loads(CLASSES_JSON.read_text(encoding="utf-8"))
    aff = d["affordances"]
    pick = frozenset(d["pickupable"])
    return Classes(
        pickupable=pick,
        movable=frozenset(d["movable"]),
        receptacles=frozenset(d["receptacles"]),
        # Box is openable in AI2-THOR; here it is an always-open container (alfred.pddl cannot open objects).
        openable=frozenset(d["openable"]) - {"Box"},
        heatable=frozenset(aff["Heatable"]),
        coolable=frozenset(aff["Coolable"]),
        cleanable=frozenset(aff["Cleanable"]),
        toggleable=frozenset(aff["Toggleable"]),
        # Egg "slices" into EggCracked in AI2-THOR, which ALFRED's class list does not have.
        sliceable=frozenset(t for t in aff["Sliceable"] if t + "Sliced" in pick),
        contains={k: frozenset(v) for k, v in d["receptacle_objects"].items()},
        train_scenes=tuple(d.get("train_scenes", ())),
        test_scenes=tuple(d.get("test_scenes", ())),
    )


@cache
def layouts_dir() -> Path:
    spec = importlib.util.find_spec("alfworld")
    if spec is None or not spec.submodule_search_locations:
        raise FileNotFoundError("alfworld (data) is not installed: no floor-plan layouts")
    return Path(next(iter(spec.submodule_search_locations))) / "gen" / "layouts"


@cache
def floor_plans() -> tuple[str, ...]:
    """The 120 floor plans with layouts, in scene-number order ("FloorPlan1", ..., "FloorPlan430")."""
    names = [p.name.split("-")[0] for p in layouts_dir().glob("FloorPlan*-openable.json")]
    return tuple(sorted(names, key=lambda n: int(n[len("FloorPlan"):])))


@dataclass(frozen=True)
class ReceptacleSpec:
    id: str
    type: str
    location: int
    openable: bool
    source_id: str  # the AI2-THOR objectId in the layout file ("Cabinet|+00.68|+00.50|-02.20"); a type if none


@dataclass(frozen=True)
class DeviceSpec:
    """A fixed toggleable thing that is not a receptacle: Faucet, DeskLamp, FloorLamp."""

    id: str
    type: str
    location: int


@dataclass(frozen=True)
class FloorPlan:
    name: str
    object_types: frozenset[str]  # every type the layout lists
    receptacles: tuple[ReceptacleSpec, ...]
    devices: tuple[DeviceSpec, ...]
    poses: tuple[tuple[float, float, int, int], ...]  # per location: x, z, rotation, horizon
    distance: tuple[tuple[int, ...], ...]  # navigation cost in grid steps between locations

    @property
    def receptacle_types(self) -> frozenset[str]:
        return frozenset(r.type for r in self.receptacles)


def _crc_rng(name: str) -> random.Random:
    return random.Random(zlib.crc32(name.encode()))


@cache
def floor_plan(name: str) -> FloorPlan:
    """The static part of a floor plan; raises KeyError for an unknown name."""
    d = layouts_dir()
    path = d / f"{name}-openable.json"
    if not path.exists():
        raise KeyError(f"unknown floor plan '{name}' (known: FloorPlan1..30, 201..230, 301..330, 401..430)")
    openable = json.loads(path.read_text(encoding="utf-8"))
    types = frozenset(json.loads((d / f"{name}-objects.json").read_text(encoding="utf-8")))
    cls = classes()
    pose_index: dict[tuple[float, float], int] = {}
    poses: list[tuple[float, float, int, int]] = []
    raw: list[tuple[str, str, int]] = []
    for key in sorted(openable):
        parts = key.split("|")
        rtype = _TYPE_ALIASES.get(parts[-1] if len(parts) > 4 else parts[0], parts[-1] if len(parts) > 4 else parts[0])
        x, z, rot, hor = openable[key]
        loc = pose_index.setdefault((x, z), len(poses))
        if loc == len(poses):
            poses.append((float(x), float(z), int(rot), int(hor)))
        raw.append((rtype, key, loc))
    rng = _crc_rng(name)
    present = {t for t, _, _ in raw}
    counter_locs = [loc for t, _, loc in raw if t == "CounterTop"] or [loc for _, _, loc in raw]
    for t in sorted(types):  # receptacles the layout lists but gives no pose for: next to a counter
        rt = _TYPE_ALIASES.get(t, t)
        if rt in cls.receptacles and rt not in present and rt not in cls.movable:
            locs = counter_locs if rt in _APPLIANCES else [loc for _, _, loc in raw]
            raw.append((rt, t, rng.choice(locs)))
            present.add(rt)
    numbers: dict[str, int] = {}
    recs = []
    for rtype, source, loc in raw:
        numbers[rtype] = numbers.get(rtype, 0) + 1
        recs.append(ReceptacleSpec(f"{rtype}|{numbers[rtype]}", rtype, loc, rtype in cls.openable, source))
    devices = []
    basins = [r for r in recs if r.type in ("SinkBasin", "BathtubBasin")]
    for i, b in enumerate(basins, 1):
        devices.append(DeviceSpec(f"Faucet|{i}", "Faucet", b.location))
    for lamp in ("DeskLamp", "FloorLamp"):
        if lamp in types:
            hosts = [r.location for r in recs if r.type in _LAMP_HOSTS] if lamp == "DeskLamp" else []
            devices.append(DeviceSpec(f"{lamp}|1", lamp, rng.choice(hosts or [r.location for r in recs])))
    dist = tuple(tuple(round((abs(a[0] - b[0]) + abs(a[1] - b[1])) / GRID) for b in poses) for a in poses)
    return FloorPlan(name, types, tuple(recs), tuple(devices), tuple(poses), dist)
