"""Node-, edge- and state-level verification and the feedback it gives."""

from __future__ import annotations

import pytest

from graphthink.plan import Step, parse_completion
from graphthink.planner.objects import ObjectsError, load_objects, split_objects
from graphthink.planner.verify import Level, verify_completion, verify_steps

ENV = {"obj": ["Apple", "Knife", "Tomato", "TomatoSliced"], "rec": ["CounterTop", "Fridge", "Microwave", "SinkBasin"],
       "mov": ["Bowl"], "spec": ["Fridge", "Microwave", "SinkBasin"]}


def S(text: str) -> Step:
    return Step.parse(text)


def test_valid_plan_passes_all_levels(alfred_domain):
    v = verify_steps(alfred_domain, [S("PickupObject(Knife)"), S("SliceObject(Tomato)"),
                                     S("PutObject(Knife, CounterTop)"), S("PickupObject(TomatoSliced)"),
                                     S("CoolObject(TomatoSliced)"), S("PutObject(TomatoSliced, CounterTop)")], ENV)
    assert v.valid and v.graph_ok and not v.errors


def test_edge_error_names_allowed_successors(alfred_domain):
    v = verify_steps(alfred_domain, [S("PickupObject(Apple)"), S("PickupObject(Knife)")], ENV)
    assert not v.ok(Level.EDGE) and not v.graph_ok
    err = next(e for e in v.errors if e.kind == "transition")
    assert err.step == 2 and "PutObject" in err.fix and "PickupObject [A]" not in err.fix


def test_node_error_lists_valid_objects_of_the_class(alfred_domain):
    v = verify_steps(alfred_domain, [S("PickupObject(Banana)")], ENV)
    err = next(e for e in v.errors if e.kind == "hallucination")
    assert "Banana" in err.message and "Apple" in err.fix and "CounterTop" not in err.fix
    v = verify_steps(alfred_domain, [S("PickupObject(CounterTop)")], ENV)
    assert not v.ok(Level.NODE)


def test_state_level_catches_put_without_holding(alfred_domain):
    plan = [S("OpenObject(Fridge)"), S("GotoLocation(CounterTop)"), S("PutObject(Apple, CounterTop)")]
    v = verify_steps(alfred_domain, plan, ENV)
    assert v.graph_ok and not v.ok(Level.STATE) and not v.valid
    err = next(e for e in v.errors if e.kind == "precondition")
    assert err.step == 3 and "PickupObject(Apple)" in err.fix


def test_slices_need_slicing_first(alfred_domain):
    v = verify_steps(alfred_domain, [S("PickupObject(TomatoSliced)")], ENV)
    err = next(e for e in v.errors if e.kind == "precondition")
    assert "SliceObject(Tomato, Knife)" in err.fix


def test_arg_count_unknown_action_and_format(alfred_domain):
    v = verify_steps(alfred_domain, [S("PickupObject(Apple, Knife)"), S("Teleport(Apple)")], ENV)
    assert [e.kind for e in v.errors] == ["arg_count", "hallucination"]
    v = verify_completion(alfred_domain, parse_completion("no tags here"), ENV)
    assert v.errors[0].kind == "parsing" and not v.graph_ok
    assert verify_steps(alfred_domain, [], ENV).errors[0].kind == "empty"


def test_objects_flat_list_json_file_and_errors(alfred_domain, tmp_path):
    env = split_objects(alfred_domain, ["Tomato", "Fridge", "Bowl"])
    assert env["obj"] == ["Tomato", "TomatoSliced"] and "Fridge" in env["rec"] and "Fridge" in env["spec"]
    f = tmp_path / "o.json"
    f.write_text('{"obj": ["Apple"], "rec": ["CounterTop"]}')
    assert load_objects(alfred_domain, str(f))["obj"] == ["Apple"]
    f.write_text('{"obj": [')
    try:
        load_objects(alfred_domain, str(f))
    except ObjectsError as err:
        assert str(err).startswith(f"{f}:1:")
    else:
        raise AssertionError("bad JSON accepted")
    f.write_text('{"obj": [], "rec": []}')
    for empty in (" , ", str(f)):
        with pytest.raises(ObjectsError, match="no scene objects given"):
            load_objects(alfred_domain, empty)


def test_one_object_in_two_arguments_is_an_affordance_error(alfred_domain):
    plan = [S("PickupObject(Apple)"), S("PutPickObject(Apple, Bowl)"), S("PutObject(Bowl, Bowl)")]
    v = verify_steps(alfred_domain, plan, ENV)
    assert v.graph_ok and not v.ok(Level.STATE) and not v.valid
    err = next(e for e in v.errors if e.kind == "affordance")
    assert err.step == 3 and "'Bowl'" in err.message and "different object" in err.fix
    assert verify_steps(alfred_domain, [*plan[:2], S("PutObject(Bowl, CounterTop)")], ENV).valid
