"""Perception of the symbolic ALFRED world (graphthink.envs.alfred) as scene-graph observations.

Positions: a receptacle's centre is the (x, z) in its AI2-THOR objectId from alfworld's layout
("Cabinet|+00.68|+00.50|-02.20" -> (0.68, -2.20)); an object lies at its receptacle's centre. Receptacles the
layout gives no coordinates for (appliances placed next to a counter) and devices stand one metre ahead of
their location's layout pose, which alfworld chose to look at them.
The agent stands at its location's layout pose (x, z). The world keeps no agent heading, so it is derived
from the navigation direction: after going to a target the agent faces that target; otherwise it faces the
layout pose's rotation. Re-observation (conflict correction) is a fresh look at the current location: the
world's perception noise is re-sampled.
"""

from __future__ import annotations

import math

from graphthink.envs.alfred import AlfredWorld
from graphthink.envs.alfred import Observation as WorldObservation
from graphthink.memory.memory import Observation, Sighting
from graphthink.memory.view import Pose, bearing


def _ahead(world: AlfredWorld, location: int) -> tuple[float, float]:
    """One metre straight ahead of a location's layout pose (what the pose was chosen to look at)."""
    x, z, rot, _ = world.plan.poses[location]
    return (x + math.sin(math.radians(rot)), z + math.cos(math.radians(rot)))


def receptacle_position(world: AlfredWorld, rid: str) -> tuple[float, float]:
    """The (x, z) centre of a receptacle or device (see the module doc for those without coordinates)."""
    rec = world.receptacles.get(rid)
    if rec is None:
        return _ahead(world, world.devices[rid].location)
    parts = rec.source_id.split("|")
    try:
        return (float(parts[1]), float(parts[3]))
    except (IndexError, ValueError):
        return _ahead(world, rec.location)


class WorldPerception:
    """Turns the world's observations into scene-graph observations; keeps the agent's derived heading."""

    def __init__(self, world: AlfredWorld) -> None:
        self.world = world
        self.facing: str | None = None  # the instance the agent last navigated to

    def pose(self) -> Pose:
        x, z, rot, _ = self.world.plan.poses[self.world.location]
        w = self.world
        facing = self.facing
        if facing in w.objects:  # went to an object: face the receptacle it lies in
            facing = next((a for a in w.ancestors(facing) if a in w.receptacles), None)
        if facing and w.location_of(facing) == w.location:
            target = receptacle_position(w, facing)
            return Pose(x, z, bearing((x, z), target) if (x, z) != target else float(rot))
        return Pose(x, z, float(rot))

    def look(self, obs: WorldObservation | None = None) -> Observation:
        w = self.world
        obs = obs if obs is not None else w.observe()
        sightings = []
        for rid in obs.receptacles:
            attrs = {"opened": rid not in obs.closed} if w.receptacles[rid].openable else {}
            sightings.append(Sighting(rid, w.type_of(rid), receptacle_position(w, rid), attrs=attrs))
        for did in obs.devices:
            sightings.append(Sighting(did, w.type_of(did), receptacle_position(w, did),
                                      attrs={"is_on": did in w.on}))
        parents = {s.id: s.parent for s in obs.objects}
        for s in obs.objects:
            host = s.parent
            while host in parents:  # inside a bowl: the bowl's receptacle gives the position
                host = parents[host]
            pos = receptacle_position(w, host) if host in w.receptacles else None
            rtype = w.type_of(s.parent) if s.parent else None
            sightings.append(Sighting(s.id, s.type, pos, s.parent, rtype, attrs=_flags(w, s.id)))
        covered = tuple(r for r in obs.receptacles if r not in obs.closed)
        return Observation(self.pose(), tuple(sightings), covered)

    def reobserve(self, node_id: str) -> Sighting | None:
        """Look again from here (fresh noise); the sighting of `node_id`, or None if it is not seen."""
        again = self.look()
        return next((s for s in again.sightings if s.id == node_id), None)


def _flags(world: AlfredWorld, oid: str) -> dict[str, object]:
    return {k: v for k, v in world.state(oid).items() if v and k in ("hot", "cold", "clean", "sliced")}
