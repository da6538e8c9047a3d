"""Viewpoint capture (paper 3.3): extract relations only when the object lies in the agent's forward view.

AI2-THOR convention: positions are (x, z) on the floor plane, a heading (rotation) of 0° faces +z and 90° faces
+x. An object is in the forward view when the angle between the heading and the direction from the agent to
the object's centre is at most 45°. Where the world gives no heading, `Pose.moved_to` derives it from the
direction of the last navigation move (the agent faces where it walked).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

FORWARD_VIEW_DEG = 45.0


def bearing(src: tuple[float, float], dst: tuple[float, float]) -> float:
    """Heading in degrees [0, 360) that faces from `src` to `dst`."""
    return math.degrees(math.atan2(dst[0] - src[0], dst[1] - src[1])) % 360.0


def angular_deviation(a: float, b: float) -> float:
    """Smallest absolute difference between two headings, in degrees [0, 180]."""
    d = abs(a - b) % 360.0
    return 360.0 - d if d > 180.0 else d


@dataclass(frozen=True)
class Pose:
    x: float
    z: float
    heading: float | None = None

    @property
    def xz(self) -> tuple[float, float]:
        return (self.x, self.z)

    def moved_to(self, x: float, z: float, heading: float | None = None) -> Pose:
        """The pose after walking to (x, z): the given heading, else the walking direction, else unchanged."""
        if heading is None and (x, z) != (self.x, self.z):
            heading = bearing(self.xz, (x, z))
        return Pose(x, z, self.heading if heading is None else heading)


def in_forward_view(pose: Pose, target: tuple[float, float] | None, limit: float = FORWARD_VIEW_DEG) -> bool:
    """True when `target` is within `limit` degrees of the heading. Unknown heading or position: no capture,
    except for an object at the agent's own spot (distance ~0), which is always in view."""
    if target is None or pose.heading is None:
        return False
    if math.dist(pose.xz, target) < 1e-6:
        return True
    return angular_deviation(pose.heading, bearing(pose.xz, target)) <= limit
