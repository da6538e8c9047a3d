"""The verify -> feedback -> correct loop with a scripted backend: malformed outputs never crash it."""

from __future__ import annotations

import json

import pytest

from graphthink.planner import Planner, ScriptedBackend

ENV = {"obj": ["Apple", "Knife"], "rec": ["CounterTop", "Microwave"], "mov": ["Bowl"], "spec": ["Microwave"]}
GOOD = ('<think>hold it, heat it, place it</think><answer>{"high_level": ["PickupObject(Apple)", '
        '"HeatObject(Apple)", "PutObject(Apple, CounterTop)"]}</answer>')
MALFORMED = ["", "   ", GOOD[:57], '<think></think><answer>{"high_level": [PickupObject(Apple)]}</answer>',
             '<think></think><answer>{"plan": []}</answer>',
             '<think></think><answer>{"high_level": ["Juggle(Apple)", "PickupObject(Apple, Bowl, Knife)"]}</answer>',
             "x" * 100_000, "<think>" + "y" * 100_000, '<think></think><answer>{"high_level": 5}</answer>',
             '<think></think><answer>{"high_level": [["PickupObject", "Apple"], {"action": 3}]}</answer>',
             "\x00\ud800 binary", '<answer>' * 5000]


@pytest.mark.parametrize("bad", MALFORMED, ids=range(len(MALFORMED)))
def test_malformed_output_becomes_classified_error_and_feedback(alfred_domain, bad):
    backend = ScriptedBackend([bad, GOOD])
    result = Planner(alfred_domain, backend).plan("Put a hot apple on the counter.", ENV)
    first = result.first.verification
    assert not first.valid and first.errors
    assert first.errors[0].kind in {"parsing", "hallucination", "arg_count", "empty", "transition", "precondition"}
    assert result.valid and result.iterations == 2
    correction = backend.prompts[1]
    assert "A verifier found these problems:" in correction and first.errors[0].message[:40] in correction
    assert len(correction) < len(backend.prompts[0]) + 4000  # the 100 kB output is not echoed whole


def test_loop_stops_at_max_iterations_and_keeps_best(alfred_domain):
    bad_edge = '<think></think><answer>{"high_level": ["PickupObject(Apple)", "PickupObject(Knife)"]}</answer>'
    backend = ScriptedBackend([bad_edge, "", "garbage", GOOD])
    result = Planner(alfred_domain, backend, max_iterations=3).plan("Heat the apple.", ENV)
    assert result.iterations == 3 and len(backend.prompts) == 3 and not result.valid
    assert [s.text() for s in result.plan] == ["PickupObject(Apple)", "PickupObject(Knife)"]
    assert any(e.kind == "transition" for e in result.errors)
    assert "PutObject" in backend.prompts[1]  # feedback lists the allowed successors


def test_without_verification_one_generation(alfred_domain):
    backend = ScriptedBackend(["garbage", GOOD])
    result = Planner(alfred_domain, backend, verify=False).plan("Heat the apple.", ENV)
    assert result.iterations == 1 and not result.valid


def test_constrained_planner_passes_the_grammar_to_the_backend(alfred_domain):
    backend = ScriptedBackend([GOOD])
    result = Planner(alfred_domain, backend, constrained=True).plan("Heat the apple.", ENV)
    assert result.valid and backend.constraints[0] and "after_PickupObject" in backend.constraints[0]
    data = result.to_json()
    assert set(data) == {"plan", "valid", "errors", "iterations", "seconds"}
    json.dumps(data)
