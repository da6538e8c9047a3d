"""Scene-graph memory: key objects, viewpoint rule, plausibility filter, conflict correction, interactions, bound."""

from __future__ import annotations

import pytest

from graphthink.domain import load_domain
from graphthink.memory.graph import AGENT, Triple
from graphthink.memory.memory import Observation, SceneGraphMemory, Sighting, build_memory
from graphthink.memory.view import Pose, angular_deviation, bearing, in_forward_view
from graphthink.memory.vocab import Vocabulary, camel_words


@pytest.fixture(scope="module")
def vocab() -> Vocabulary:
    return Vocabulary(load_domain())


FACING_NORTH = Pose(0.0, 0.0, 0.0)  # heading 0 faces +z
AHEAD = (0.0, 1.0)


def apple_on(rec: str, rtype: str = "CounterTop", pos=AHEAD, oid: str = "Apple|1") -> Sighting:
    return Sighting(oid, "Apple", pos, rec, rtype)


def test_camel_case_split():
    assert camel_words("CounterTop") == ["counter", "top"]
    assert camel_words("TVStand") == ["tv", "stand"]


def test_key_objects_from_words_synonyms_and_verbs(vocab):
    keys = vocab.key_objects("Put a chilled tomato slice on the dining table.")
    assert {"Tomato", "DiningTable", "Fridge", "Knife", "TomatoSliced"} <= keys.types
    assert "Apple" not in keys.types
    scene = vocab.key_objects("Put two cellphones on the table", ["CellPhone", "SideTable", "Bed"])
    assert scene.types == {"CellPhone", "SideTable"}
    assert ("table", ("SideTable",)) in scene.mentions
    lamp = vocab.key_objects("Examine the alarm clock under the lamp", ["AlarmClock", "FloorLamp"])
    assert lamp.types == {"AlarmClock", "FloorLamp"}


def test_forward_view_rule():
    assert bearing((0, 0), (1, 0)) == pytest.approx(90.0)
    assert angular_deviation(350, 10) == pytest.approx(20.0)
    assert in_forward_view(FACING_NORTH, (0.9, 1.0))  # ~42°
    assert not in_forward_view(FACING_NORTH, (1.1, 1.0))  # ~48°
    assert not in_forward_view(FACING_NORTH, (0.0, -1.0))
    assert not in_forward_view(Pose(0, 0, None), AHEAD)
    assert Pose(0, 0).moved_to(0, 2).heading == pytest.approx(0.0)
    assert Pose(0, 0).moved_to(-1, 0).heading == pytest.approx(270.0)


def test_viewpoint_capture_skips_objects_behind(vocab):
    mem = build_memory(vocab, "Put an apple on the counter top")
    mem.observe(Observation(FACING_NORTH, (apple_on("CounterTop|1", pos=(0.0, -1.0)),)))
    assert mem.graph.triples == ()
    mem.observe(Observation(FACING_NORTH, (apple_on("CounterTop|1"),)))
    assert mem.graph.triples == (Triple("Apple|1", "on", "CounterTop|1"),)


def test_plausibility_rules(vocab):
    assert "fixed" in vocab.plausible("SideTable", "on", "CounterTop")
    assert vocab.plausible("Apple", "in", "Fridge") == ""
    assert vocab.plausible("Pillow", "in", "Microwave")  # VAL_RECEPTACLE_OBJECTS
    assert vocab.plausible("Apple", "on", "DeskLamp")  # not a receptacle
    mem = build_memory(vocab, "Put a pillow in the microwave")
    mem.observe(Observation(FACING_NORTH, (Sighting("Pillow|1", "Pillow", AHEAD, "Microwave|1", "Microwave"),)))
    assert mem.graph.triples == ()
    assert mem.rejected and "never" in mem.rejected[0][1]


def test_task_relevance_filter(vocab):
    mem = build_memory(vocab, "Put an apple in the fridge")
    mem.observe(Observation(FACING_NORTH, (Sighting("Fork|1", "Fork", AHEAD, "CounterTop|1", "CounterTop"),
                                           apple_on("CounterTop|1"))))
    assert "Fork|1" not in mem.graph.nodes
    assert Triple("Apple|1", "on", "CounterTop|1") in mem.graph


TABLE = "Put an apple on the dining table"


def on_table(oid: str = "Apple|1") -> Sighting:
    return apple_on("DiningTable|1", "DiningTable")


def test_conflict_second_look_confirms_new(vocab):
    mem = build_memory(vocab, TABLE, reobserve=on_table)
    mem.observe(Observation(FACING_NORTH, (apple_on("CounterTop|1"),)))
    mem.observe(Observation(FACING_NORTH, (apple_on("DiningTable|1", "DiningTable"),)))
    assert mem.graph.location("Apple|1") == Triple("Apple|1", "on", "DiningTable|1")
    assert len([t for t in mem.graph.triples if t.subject == "Apple|1"]) == 1


def test_conflict_second_look_confirms_old(vocab):
    mem = build_memory(vocab, TABLE, reobserve=lambda oid: apple_on("CounterTop|1"))
    mem.observe(Observation(FACING_NORTH, (apple_on("CounterTop|1"),)))
    mem.observe(Observation(FACING_NORTH, (apple_on("DiningTable|1", "DiningTable"),)))
    assert mem.graph.location("Apple|1") == Triple("Apple|1", "on", "CounterTop|1")
    assert any("confirmed" in why for _, why in mem.rejected)


def test_conflict_unsettled_drops_both(vocab):
    mem = build_memory(vocab, TABLE, reobserve=lambda oid: None)
    mem.observe(Observation(FACING_NORTH, (apple_on("CounterTop|1"),)))
    mem.observe(Observation(FACING_NORTH, (apple_on("DiningTable|1", "DiningTable"),)))
    assert mem.graph.location("Apple|1") is None


def test_interaction_is_authoritative_over_one_noisy_look(vocab):
    mem = SceneGraphMemory(vocab, vocab.key_objects(TABLE), reobserve=on_table)
    mem.interact("PutObject", "Apple|1", "Apple", "DiningTable|1", "DiningTable")
    mem.observe(Observation(FACING_NORTH, (apple_on("CounterTop|1"),)))  # one wrong look, the second disagrees
    assert mem.graph.location("Apple|1") == Triple("Apple|1", "on", "DiningTable|1")
    assert any("second look confirmed" in why for _, why in mem.rejected)


def test_interactions_replace_outdated_relations(vocab):
    mem = build_memory(vocab, "Heat an apple and put it on the counter top")
    mem.observe(Observation(FACING_NORTH, (apple_on("CounterTop|1"),)))
    mem.interact("PickupObject", "Apple|1", "Apple")
    assert mem.graph.location("Apple|1") == Triple("Apple|1", "held", AGENT)
    mem.interact("OpenObject", "Microwave|1", "Microwave")
    mem.interact("PutObject", "Apple|1", "Apple", "Microwave|1", "Microwave")
    mem.interact("CloseObject", "Microwave|1", "Microwave")
    mem.interact("ToggleObjectOn", "Microwave|1", "Microwave")
    assert mem.graph.location("Apple|1") == Triple("Apple|1", "in", "Microwave|1")
    assert mem.graph.nodes["Apple|1"].attrs["hot"] is True
    assert mem.graph.nodes["Microwave|1"].attrs == {"opened": False, "is_on": True}
    assert [t for t in mem.graph.triples if t.subject == "Apple|1"] == [Triple("Apple|1", "in", "Microwave|1")]


def test_missing_key_object_is_rechecked_then_dropped(vocab):
    looks = iter([None])
    mem = build_memory(vocab, "Put an apple in the fridge", reobserve=lambda oid: next(looks))
    counter = Sighting("CounterTop|1", "CounterTop", AHEAD)
    mem.observe(Observation(FACING_NORTH, (counter, apple_on("CounterTop|1"))))
    mem.observe(Observation(FACING_NORTH, (counter,), covered=("CounterTop|1",)))
    assert mem.graph.location("Apple|1") is None


def test_memory_is_bounded_and_keeps_key_objects(vocab):
    mem = build_memory(vocab, "Put an apple in the fridge", max_nodes=6)
    sights = [Sighting(f"Fridge|{i}", "Fridge", AHEAD, attrs={"opened": False}) for i in range(10)]
    mem.observe(Observation(FACING_NORTH, (*sights, apple_on("CounterTop|1"))))
    assert len(mem.graph.nodes) <= 6
    assert "Apple|1" in mem.graph.nodes and "CounterTop|1" in mem.graph.nodes


def test_prompt_lines_use_readable_names(vocab):
    mem = build_memory(vocab, "Put an apple in the fridge")
    mem.observe(Observation(FACING_NORTH, (apple_on("CounterTop|1"),
                                           Sighting("Fridge|1", "Fridge", AHEAD, attrs={"opened": False}))))
    assert "(Apple_1, on, CounterTop_1)" in mem.lines()
    assert "Fridge_1: opened=False" in mem.lines()
    assert mem.closed_containers("Apple") == ["Fridge"]


def test_world_perception_positions_and_derived_heading():
    from graphthink.envs.alfred import Action, AlfredWorld
    from graphthink.memory.alfred import WorldPerception, receptacle_position

    world = AlfredWorld.from_floor_plan("FloorPlan1", 0)
    assert receptacle_position(world, "Cabinet|1") == pytest.approx((0.68, -2.20))
    perception = WorldPerception(world)
    world.step(Action("GotoLocation", "Fridge|1"))
    perception.facing = "Fridge|1"
    pose = perception.pose()
    assert in_forward_view(pose, receptacle_position(world, "Fridge|1"), limit=1e-6)  # faces where it walked
    obs = perception.look()
    assert {s.id for s in obs.sightings} >= set(world.receptacles_at(world.location))


def test_memory_stays_small_in_real_episodes(vocab):
    from graphthink.loop import LoopConfig, run_episode
    from graphthink.replanning.mismatch import mismatch_tasks
    from graphthink.replanning.replanner import Replanner

    domain = vocab.domain
    for ep in mismatch_tasks(2):
        tr = run_episode(domain, vocab, ep, Replanner(domain), LoopConfig(max_nodes=8))
        assert len(tr.scene_graph["nodes"]) <= 8
        located = [t[0] for t in tr.scene_graph["triples"] if t[1] in ("in", "on", "held")]
        assert len(located) == len(set(located))  # one location per instance: no contradicting triples
