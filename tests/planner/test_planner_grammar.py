"""The decoding grammar's language is exactly the graph-valid plans over the scene's objects."""

from __future__ import annotations

import random

import pytest
import xgrammar as xgr

from compiler.backends.decoding import write_decoding_files
from graphthink.plan import Step, format_answer
from graphthink.planner.verify import env_members, verify_steps
from gtdomain.decoding import plan_grammar

ENV = {"obj": ["Apple", "Knife", "Tomato", "TomatoSliced"], "rec": ["CounterTop", "Fridge", "Microwave"],
       "mov": ["Bowl"], "spec": ["Fridge", "Microwave"], "fixture": []}


def accepts(grammar: str, steps: list[Step], think: str = "") -> bool:
    return xgr.testing._is_grammar_accept_string(xgr.Grammar.from_ebnf(grammar), format_answer(steps, think))


def random_walk(domain, rng: random.Random, length: int) -> list[Step]:
    steps, node = [], None
    for _ in range(length):
        options = domain.start_subtasks if node is None else domain.successors[node]
        node = rng.choice(list(options))
        sub = domain.subtask_by_name[node]
        steps.append(Step(node, tuple(rng.choice(env_members(domain, ENV, p.classes)) for p in sub.params)))
    return steps


def mutate(domain, rng: random.Random, steps: list[Step]) -> list[Step]:
    steps = list(steps)
    i = rng.randrange(len(steps))
    kind = rng.choice(["action", "object", "unknown", "arity"])
    s = steps[i]
    if kind == "action":
        steps[i] = Step(rng.choice([x.name for x in domain.subtasks]), s.args)
    elif kind == "object" and s.args:
        args = list(s.args)
        args[rng.randrange(len(args))] = rng.choice(["Banana", "Bowl", "CounterTop", "Microwave", "Apple"])
        steps[i] = Step(s.action, tuple(args))
    elif kind == "unknown":
        steps[i] = Step("FlyObject", s.args)
    else:
        steps[i] = Step(s.action, (*s.args, "Apple"))
    return steps


def test_grammar_language_equals_graph_valid_plans(alfred_domain):
    grammar = plan_grammar(alfred_domain, ENV, think="free", max_steps=8)
    rng = random.Random(7)
    seen = {True: 0, False: 0}
    for _ in range(150):
        plan = random_walk(alfred_domain, rng, rng.randint(1, 8))
        if rng.random() < 0.6:
            plan = mutate(alfred_domain, rng, plan)
        expected = verify_steps(alfred_domain, plan, ENV).graph_ok
        assert accepts(grammar, plan, "some thoughts") == expected, [s.text() for s in plan]
        seen[expected] += 1
    assert seen[True] > 20 and seen[False] > 20


def test_grammar_length_bounds_and_think_modes(alfred_domain):
    plan = [Step("PickupObject", ("Apple",)), Step("HeatObject", ("Apple", "Microwave")),
            Step("PutObject", ("Apple", "CounterTop"))]
    assert accepts(plan_grammar(alfred_domain, ENV, max_steps=3), plan)
    assert not accepts(plan_grammar(alfred_domain, ENV, max_steps=2), plan)
    assert not accepts(plan_grammar(alfred_domain, ENV, min_steps=4), plan)
    assert accepts(plan_grammar(alfred_domain, ENV, min_steps=3), plan)
    empty = plan_grammar(alfred_domain, ENV, think="empty")
    assert accepts(empty, plan) and not accepts(empty, plan, "x")
    assert not accepts(plan_grammar(alfred_domain, ENV), [])


def test_default_spec_argument_may_be_omitted_only_when_present(alfred_domain):
    g = plan_grammar(alfred_domain, ENV)
    assert accepts(g, [Step("PickupObject", ("Apple",)), Step("HeatObject", ("Apple",))])
    # CleanObject defaults to SinkBasin, which this scene lacks: the argument must be written.
    assert not accepts(g, [Step("PickupObject", ("Apple",)), Step("CleanObject", ("Apple",))])
    assert not accepts(g, [Step("ToggleObject", ())])


def test_no_plan_possible_is_a_clear_error(alfred_domain):
    with pytest.raises(ValueError, match="no graph-valid plan"):
        plan_grammar(alfred_domain, {"obj": [], "rec": [], "mov": [], "spec": []})


def test_write_decoding_files(alfred_domain, tmp_path):
    files = write_decoding_files(alfred_domain, tmp_path)
    assert sorted(files) == ["decoding/plan_all_objects.ebnf", "decoding/spec.json"]
    xgr.Grammar.from_ebnf((tmp_path / "decoding/plan_all_objects.ebnf").read_text())
