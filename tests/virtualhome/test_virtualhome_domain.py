"""domains/virtualhome.gt and the cross-domain layer compile; their graphs have the edges the design needs."""

from __future__ import annotations

import json
from pathlib import Path

from compiler import check_file
from compiler.taskgraph import explain

ROOT = Path(__file__).resolve().parents[2]


def test_virtualhome_compiles_without_diagnostics():
    domain, diags, _ = check_file(ROOT / "domains" / "virtualhome.gt")
    # 'init none': the start state comes from the scene graph, so no W704 either
    assert domain is not None and diags == []
    assert domain.init == () and len(domain.start_subtasks) == len(domain.subtasks)


def test_cross_domain_warns_only_about_virtualhome_only_nodes():
    domain, diags, _ = check_file(ROOT / "domains" / "alfred_virtualhome.gt")
    assert domain is not None
    assert {d.code for d in diags} == {"W703"}  # new nodes have no AI2-THOR translation
    assert all("'alfred'" in d.message for d in diags)


def test_meta_classes_come_from_simulator_properties(vh):
    props = json.loads((ROOT / "domains" / "data" / "virtualhome_classes.json").read_text())["properties"]
    grabbable = vh.metaclass_by_name["grabbable"].members
    assert "washing_machine" not in grabbable and "soap" in grabbable
    # the simulator grabs water without the property (GT programs grab it to pour it)
    assert {m for m in grabbable if "GRABBABLE" not in props[m]} == {"water"}
    assert all("HAS_SWITCH" in props[m] for m in vh.metaclass_by_name["switchable"].members)


def test_laundry_edges_and_seated_walks(vh):
    assert ("PickUp", "Put") in vh.edge_set and ("Put", "SwitchOn") in vh.edge_set
    assert ("Sit", "Walk") not in vh.edge_set and ("Sit", "StandUp") in vh.edge_set
    assert ("Walk", "StandUp") in vh.edge_set  # allow Walk -> * (the simulator refuses it while standing)
    assert explain(vh, "Sit", "Walk").origin == "forbid"


def test_persisting_preconditions_give_edges_from_any_step(vh):
    """Put -> Close (the dishwasher is open since the Open two steps back), Rinse -> SwitchOff, Sit -> Read: edges
    the GT programs need; the compatibility rule alone (p establishes a precondition of q) has none of them."""
    for edge in [("Put", "Close"), ("Rinse", "SwitchOff"), ("Sit", "Read"), ("Open", "Put")]:
        assert edge in vh.edge_set, edge
        assert explain(vh, *edge).origin == "allow"
    assert explain(vh, "Sit", "Sleep").origin == "compatibility"  # Sit establishes resting, Sleep's precondition
    assert ("Sit", "Walk") not in vh.edge_set and ("Walk", "Walk") not in vh.edge_set  # the forbids still win


def test_every_subtask_translates_to_virtualhome_actions(vh):
    actions = {a.name for t in vh.targets if t.name == "virtualhome" for a in t.actions}
    assert set(vh.translations["virtualhome"]) == set(vh.subtask_by_name)
    assert {s.action for tr in vh.translations["virtualhome"].values() for s in tr.steps} <= actions


def test_cross_domain_new_nodes_get_edges_from_compatibility(alf_vh):
    edges = {(e.source, e.target): e for e in alf_vh.edges}
    e = edges[("PutInWashingMachine", "RunWashingMachine")]
    assert e.origin == "compatibility" and any("opened(w)" in x for x in e.established)
    assert edges[("PickupObject", "PutInWashingMachine")].origin == "compatibility"
    assert ("RunWashingMachine", "PutInWashingMachine") not in edges  # it needs a held object
    assert set(alf_vh.translations["virtualhome"]) == set(alf_vh.subtask_by_name)


def test_name_map_points_at_scene_classes():
    names = json.loads((ROOT / "domains" / "data" / "virtualhome_names.json").read_text())["alfred"]
    scene = set(json.loads((ROOT / "domains" / "data" / "virtualhome_classes.json").read_text())["thing"])
    assert all(set(v) <= scene for v in names.values())
