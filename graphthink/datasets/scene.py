"""Per-scene data a generator needs: the objects per meta-class, the grounded steps, what is reachable."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from graphthink.datasets.affordances import alfred_affordances
from graphthink.domain import load_domain
from graphthink.envs.alfred import AlfredWorld
from graphthink.search import GroundStep, ground_steps, reachable_atoms
from gtdomain.ir import Domain

# Object order of the search: defaults of spec parameters first, then where a tool (the knife after slicing)
# is put down when the task does not say (ALFRED's usual surfaces first).
ASIDE = ("CounterTop", "SinkBasin", "Microwave", "Fridge", "DeskLamp", "StoveBurner", "GarbageCan", "DiningTable",
         "SideTable", "Desk", "CoffeeTable", "Dresser", "Shelf", "TVStand", "Bed",
         "Sofa", "ArmChair", "Cabinet", "Drawer")


@dataclass(frozen=True)
class Scene:
    floor_plan: str
    domain: Domain
    env_objects: dict[str, list[str]]
    steps: tuple[GroundStep, ...]
    reachable: frozenset[tuple[str, ...]]
    unused_tools: frozenset[str] = frozenset()  # tools a row's GT plans leave alone (see tasks.draw_tools)


@lru_cache(maxsize=512)
def scene(domain_path: str, floor_plan: str) -> Scene:
    """Objects are the same for every seed of a floor plan (the seed only places them), so this is cached."""
    domain = load_domain(domain_path)
    env = AlfredWorld.from_floor_plan(floor_plan, 0).env_objects(domain)
    steps = tuple(ground_steps(domain, env, alfred_affordances().allowed, ASIDE))
    return Scene(floor_plan, domain, env, steps, reachable_atoms(domain, env, steps))
