"""Contract tests of the AI2-THOR adapter with a recording fake controller (labelled: AI2-THOR's Unity build
cannot run here). They check the controller.step calls the adapter would make for an executed oracle plan."""

from __future__ import annotations

import json
import random
from types import SimpleNamespace
from typing import Any

import pytest

from graphthink.domain import load_domain
from graphthink.envs.ai2thor_adapter import AI2ThorAdapter
from graphthink.envs.alfred import AlfredWorld
from graphthink.envs.alfred.data import layouts_dir
from graphthink.envs.alfred.sampling import sample_task
from graphthink.executor import Executor


class RecordingController:
    """FAKE ai2thor.controller.Controller: records step(**kwargs); its metadata lists the scene's objects."""

    def __init__(self, world: AlfredWorld, succeed: bool = True) -> None:
        objects = [{"objectId": r.source_id, "objectType": r.type} for r in world.plan.receptacles]
        objects += [{"objectId": f"{o.type}|fake|{o.id.split('|')[1]:>03}", "objectType": o.type}
                    for o in world.objects.values()]
        objects += [{"objectId": f"{d.type}|fake|{d.id.split('|')[1]:>03}", "objectType": d.type}
                    for d in world.devices.values()]
        self.metadata = {"objects": objects, "agent": {"position": {"x": 0.0, "y": 0.9, "z": 0.0}},
                         "lastActionSuccess": succeed, "errorMessage": "" if succeed else "blocked"}
        self.last_event = SimpleNamespace(metadata=self.metadata)
        self.calls: list[dict[str, Any]] = []

    def step(self, **kwargs: Any) -> SimpleNamespace:
        self.calls.append(kwargs)
        return self.last_event


@pytest.fixture(scope="module")
def executed():
    domain = load_domain()
    w = AlfredWorld.from_floor_plan("FloorPlan1", 0)
    st = sample_task(w, "pick_heat_then_place_in_recep", random.Random(0), sliced=True)
    assert st is not None
    res = Executor(w, domain).run_plan(st.plan, domain.task_by_name[st.task_type], st.args)
    assert res.success
    return w, res


def test_calls_follow_the_low_level_stream(executed):
    w, res = executed
    ctrl = RecordingController(w)
    out = AI2ThorAdapter(ctrl, w.plan).replay(res.low_level_trace)
    done = [t.feedback for t in res.low_level_trace if t.feedback.ok]
    assert len(ctrl.calls) == len(done) and all(r.success for r in out)
    names = [c["action"] for c in ctrl.calls]
    assert names == ["TeleportFull" if f.action.name == "GotoLocation" else f.action.name for f in done]
    assert {"SliceObject", "PutObject", "ToggleObjectOn", "OpenObject", "CloseObject", "PickupObject"} <= set(names)


def test_put_names_object_and_receptacle_with_real_layout_ids(executed):
    w, res = executed
    ctrl = RecordingController(w)
    AI2ThorAdapter(ctrl, w.plan, force_action=False).replay(res.low_level_trace)
    layout = json.loads((layouts_dir() / "FloorPlan1-openable.json").read_text())
    puts = [c for c in ctrl.calls if c["action"] == "PutObject"]
    assert puts
    for c in puts:
        assert c["receptacleObjectId"] in layout and c["objectId"] != c["receptacleObjectId"]
        assert c["forceAction"] is False
    mw = next(c for c in ctrl.calls if c["action"] == "ToggleObjectOn")
    assert mw["objectId"].startswith("Microwave|") and mw["objectId"] in layout
    slice_call = next(c for c in ctrl.calls if c["action"] == "SliceObject")
    assert slice_call["objectId"].split("|")[0] in ("Apple", "Bread", "Lettuce", "Potato", "Tomato")


def test_teleports_to_the_layout_standing_pose(executed):
    w, res = executed
    ctrl = RecordingController(w)
    AI2ThorAdapter(ctrl, w.plan).replay(res.low_level_trace)
    layout = json.loads((layouts_dir() / "FloorPlan1-openable.json").read_text())
    poses = {(p[0], p[1], p[2], p[3]) for p in layout.values()}
    tele = [c for c in ctrl.calls if c["action"] == "TeleportFull"]
    assert tele
    for c in tele:
        assert c["y"] == 0.9 and c["rotateOnTeleport"] is False
    on_layout = sum((c["x"], c["z"], c["rotation"], c["horizon"]) in poses for c in tele)
    assert on_layout == len(tele)


def test_failures_and_unknown_ids_are_reported(executed):
    w, res = executed
    ctrl = RecordingController(w, succeed=False)
    out = AI2ThorAdapter(ctrl, w.plan).replay(res.low_level_trace[:3])
    assert out and not any(r.success for r in out) and out[0].message == "blocked"
    with pytest.raises(KeyError, match=r"Apple\|9: the scene has"):
        AI2ThorAdapter(ctrl, w.plan).object_id("Apple|9")
