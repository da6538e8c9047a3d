"""Drive AI2-THOR with the executor's low-level stream (ALFRED's interaction API).

NOT RUNNABLE HERE: AI2-THOR needs its Unity build, which cannot be downloaded on this machine, and the
`ai2thor` package is not installed. The adapter accepts any object with a `.step(**kwargs)` method that
returns an event with `.metadata` (an `ai2thor.controller.Controller`, or the recording fake of the contract
tests in tests/world/test_world_ai2thor.py), so the calls it would make are tested.

    from ai2thor.controller import Controller
    controller = Controller(scene="FloorPlan1")                # ALFRED used ai2thor 2.1.0
    adapter = AI2ThorAdapter(controller, world.plan)
    results = adapter.replay(executor_result.low_level_trace)  # or adapter.send(feedback) one at a time

Mapping (the call forms of ALFRED's ai2thor 2.1.0, as alfworld's oracle controller sends them):
- GotoLocation -> `TeleportFull(x, y, z, rotateOnTeleport=False, rotation, horizon)` to the standing pose the
  layout gives for that location (the pre-computed openable points alfworld's oracle teleports to), y kept
  from the agent's metadata.
- PickupObject / OpenObject / CloseObject / ToggleObjectOn / ToggleObjectOff / SliceObject ->
  `step(action=..., objectId=..., forceAction=...)`.
- PutObject -> `step(action="PutObject", objectId=<held>, receptacleObjectId=<receptacle>, forceAction=...)`.
Instance ids map to AI2-THOR objectIds: a receptacle by its layout objectId when the scene has it, otherwise
(and for objects) the k-th object of that type in the scene's metadata, sorted by objectId ("Apple|2" -> the
second apple). Objects placed by the symbolic world's seed are not where the real scene has them; replaying
a trace in a real scene needs the placement synchronised first (`SetObjectPoses`), which is out of scope.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, Protocol

from graphthink.envs.alfred.data import FloorPlan
from graphthink.envs.alfred.types import GOTO, PUT, Feedback


class Controller(Protocol):
    def step(self, **kwargs: Any) -> Any: ...


@dataclass(frozen=True)
class ThorResult:
    """One controller call and what the simulator said (`success` from metadata["lastActionSuccess"])."""

    call: dict[str, Any]
    success: bool
    message: str = ""


class AI2ThorAdapter:
    def __init__(self, controller: Controller, plan: FloorPlan, force_action: bool = True) -> None:
        self.controller, self.plan, self.force_action = controller, plan, force_action
        self._source = {r.id: r.source_id for r in plan.receptacles}
        self._last: Any = None

    def _metadata(self) -> dict[str, Any]:
        event = self._last if self._last is not None else getattr(self.controller, "last_event", None)
        return getattr(event, "metadata", None) or {}

    def object_id(self, iid: str) -> str:
        """The AI2-THOR objectId of an instance id ("Apple|2"), from the scene's current metadata."""
        objects = self._metadata().get("objects", [])
        ids = {o["objectId"] for o in objects}
        src = self._source.get(iid)
        if src in ids:
            return src  # type: ignore[return-value]
        type_name, _, k = iid.partition("|")
        same = sorted(o["objectId"] for o in objects if o.get("objectType") == type_name)
        index = int(k) - 1 if k.isdigit() else 0
        if not 0 <= index < len(same):
            raise KeyError(f"{iid}: the scene has {len(same)} {type_name} object(s)")
        return same[index]

    def call_for(self, fb: Feedback) -> dict[str, Any]:
        """The controller.step keyword arguments for one executed low-level action."""
        a = fb.action
        if a.name == GOTO:
            x, z, rotation, horizon = self.plan.poses[fb.location]
            y = self._metadata().get("agent", {}).get("position", {}).get("y", 0.9009992)
            return {"action": "TeleportFull", "x": x, "y": y, "z": z, "rotateOnTeleport": False,
                    "rotation": rotation, "horizon": horizon}
        subject = fb.subject or a.target
        if a.name == PUT:
            return {"action": "PutObject", "objectId": self.object_id(subject),
                    "receptacleObjectId": self.object_id(fb.parent or a.receptacle or ""),
                    "forceAction": self.force_action}
        return {"action": a.name, "objectId": self.object_id(subject), "forceAction": self.force_action}

    def send(self, fb: Feedback) -> ThorResult:
        call = self.call_for(fb)
        event = self.controller.step(**call)
        self._last = event
        meta = getattr(event, "metadata", None) or {}
        return ThorResult(call, bool(meta.get("lastActionSuccess", False)), str(meta.get("errorMessage", "")))

    def replay(self, trace: Iterable[Any]) -> list[ThorResult]:
        """Send every successful action of a trace (Feedback or executor TraceEntry items), in order."""
        out = []
        for item in trace:
            fb = item.feedback if hasattr(item, "feedback") else item
            if fb.ok:
                out.append(self.send(fb))
        return out
