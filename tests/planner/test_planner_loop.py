"""The verify -> feedback -> correct loop with a scripted backend: malformed outputs never crash it."""

from __future__ import annotations

import json

import pytest

from graphthink.plan import Step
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


LOOPING = ('<think></think><answer>{"high_level": ["PickupObject(Apple)", "HeatObject(Apple)", '
           '"PutObject(Apple, CounterTop)", "PickupObject(Apple)", "PutObject(Apple, CounterTop)", '
           '"PickupObject(Apple)", "PutObject(Apple, CounterTop)", "PickupObject(Apple)", "PutObject(Apple, Coun')


def test_output_cut_off_while_looping_is_closed_after_the_first_pass(alfred_domain):
    backend = ScriptedBackend([LOOPING, GOOD])
    result = Planner(alfred_domain, backend).plan("Put a hot apple on the counter.", ENV)
    assert result.iterations == 1 and result.valid
    assert [s.text() for s in result.plan] == ["PickupObject(Apple)", "HeatObject(Apple)",
                                               "PutObject(Apple, CounterTop)"]


def test_only_a_cut_off_loop_is_closed():
    from graphthink.plan import loop_start, looping_cuts

    assert looping_cuts(GOOD) == []  # a closed answer is left as it is
    assert looping_cuts(GOOD[:120]) == []  # cut off, no loop: still a parsing error
    twice = LOOPING.split('"PickupObject(Apple)", "PutObject(Apple, Coun')[0]
    assert looping_cuts(twice[:-2] + "]") == []  # the list is closed
    steps = [Step.parse(s) for s in ["A(x)", "B(x)", "B(x)", "C(x)", "C(x)", "C(x)"]]
    assert loop_start(steps) == (3, 1)  # the first block written three times in a row: C(x), from index 3
    assert loop_start(steps[:5]) is None
    cuts = looping_cuts(LOOPING)  # the loop (PutObject, PickupObject) starts at index 2: two places to cut
    assert [len(c) for c in cuts] == [3, 4]
