"""Replanner: verdict parsing, revision checks, rule repairs, decision sources, budget, constrained grammar."""

from __future__ import annotations

import pytest

from graphthink.domain import load_domain
from graphthink.memory.memory import Observation, Sighting, build_memory
from graphthink.memory.view import Pose
from graphthink.memory.vocab import Vocabulary
from graphthink.plan import Step
from graphthink.planner.backends import ScriptedBackend
from graphthink.replanning.backends import ReplanGenerator, revision_grammar
from graphthink.replanning.check import check_revision
from graphthink.replanning.decision import LOW_LEVEL_ERROR, SUBTASK_DONE, Trigger, parse_verdict
from graphthink.replanning.replanner import Replanner

ENV = {"obj": ["Apple", "Knife"], "rec": ["CounterTop", "DiningTable", "Fridge", "Microwave"], "mov": [],
       "spec": ["Fridge", "Microwave"], "fixture": []}
PLAN = (Step("PickupObject", ("Apple",)), Step("PutObject", ("Apple", "DiningTable")))
AHEAD = (0.0, 1.0)


@pytest.fixture(scope="module")
def domain():
    return load_domain()


@pytest.fixture(scope="module")
def vocab(domain):
    return Vocabulary(domain)


def memory_with_closed_fridge(vocab, instruction="Put an apple on the table"):
    mem = build_memory(vocab, instruction, [t for ts in ENV.values() for t in ts])
    mem.observe(Observation(Pose(0, 0, 0), (Sighting("Fridge|1", "Fridge", AHEAD, attrs={"opened": False}),
                                            Sighting("DiningTable|1", "DiningTable", AHEAD))))
    return mem


def not_found(index=0):
    return Trigger(LOW_LEVEL_ERROR, index, PLAN[index], "no usable Apple found", "not_found/not_visible", "Apple")


def revise(*steps: str) -> str:
    body = ", ".join(f'"{s}"' for s in steps)
    return f'REVISE <think>x</think><answer>{{"high_level": [{body}]}}</answer>'


def test_parse_verdict():
    assert parse_verdict("KEEP").verdict == "keep"
    assert parse_verdict("  keep the plan").verdict == "keep"
    v = parse_verdict(revise("OpenObject(Fridge)", "PickupObject(Apple)"))
    assert v.verdict == "revise" and v.steps == (Step("OpenObject", ("Fridge",)), Step("PickupObject", ("Apple",)))
    assert parse_verdict("REVISE lots of words").error
    assert parse_verdict("").verdict == "" and parse_verdict("x" * 100_000).error


def test_check_revision_uses_task_graph_and_state(domain):
    done = [Step("PickupObject", ("Apple",))]
    assert check_revision(domain, ENV, done, [Step("PutObject", ("Apple", "DiningTable"))]) == []
    problems = check_revision(domain, ENV, done, [Step("PickupObject", ("Knife",))])
    assert any("edge" in p for p in problems) and any("hand" in p for p in problems)
    assert check_revision(domain, ENV, [], [Step("PickupObject", ("Banana",))])


def test_rule_searches_closed_container_from_scene_graph(domain, vocab):
    rp = Replanner(domain)
    d = rp.decide(not_found(), "Put an apple on the table", PLAN, PLAN, memory_with_closed_fridge(vocab), ENV)
    assert d.verdict == "revise" and d.source == "rule"
    assert d.plan[:2] == (Step("OpenObject", ("Fridge",)), Step("PickupObject", ("Apple",)))
    assert "Fridge" in d.reason and rp.revisions == 1 and rp.log == [d]
    d2 = rp.decide(not_found(), "Put an apple on the table", PLAN, d.plan, memory_with_closed_fridge(vocab), ENV)
    assert d2.plan[0] == Step("OpenObject", ("Microwave",))  # the Fridge is searched: next container


def test_rule_replaces_receptacle_the_scene_lacks(domain, vocab):
    plan = (Step("PickupObject", ("Apple",)), Step("PutObject", ("Apple", "SideTable")))
    mem = memory_with_closed_fridge(vocab)
    trig = Trigger(LOW_LEVEL_ERROR, 1, plan[1], "there is no SideTable in this scene", "low_level_error/hallucination",
                   "SideTable")
    d = Replanner(domain).decide(trig, "Put an apple on the table", plan, plan, mem, ENV)
    assert d.verdict == "revise" and d.plan == (Step("PutObject", ("Apple", "DiningTable")),)


def test_subtask_check_catches_misaligned_receptacle(domain, vocab):
    plan = (Step("PickupObject", ("Apple",)), Step("PutObject", ("Apple", "CounterTop")))
    mem = memory_with_closed_fridge(vocab)
    done = Trigger(SUBTASK_DONE, 0, plan[0], "completed")
    d = Replanner(domain).decide(done, "Put an apple on the table", plan, plan, mem, ENV)
    assert d.verdict == "revise" and d.plan == (Step("PutObject", ("Apple", "DiningTable")),)
    mem = memory_with_closed_fridge(vocab, "Put an apple on the counter top")
    ok = Replanner(domain).decide(done, "Put an apple on the counter top", plan, plan, mem, ENV)
    assert ok.verdict == "keep"


def test_model_revision_is_used_when_it_verifies(domain, vocab):
    gen = ReplanGenerator(ScriptedBackend([revise("OpenObject(Fridge)", "PickupObject(Apple)",
                                                  "PutObject(Apple, DiningTable)")]))
    d = Replanner(domain, gen).decide(not_found(), "Put an apple on the table", PLAN, PLAN,
                                      memory_with_closed_fridge(vocab), ENV)
    assert d.source == "scripted" and d.verdict == "revise" and d.plan[0] == Step("OpenObject", ("Fridge",))
    prompt = gen.backend.prompts[0][1]["content"]
    for part in ("Goal: Put an apple on the table", "Original plan:", "Current subtask: PickupObject(Apple)",
                 "Feedback: no usable Apple found", "Fridge_1: opened=False"):
        assert part in prompt


@pytest.mark.parametrize("answer", ["KEEP", "no idea", revise("PutObject(Apple, Fridge)"), revise("Fly(Moon)")])
def test_unusable_model_answers_fall_back_to_rules(domain, vocab, answer):
    gen = ReplanGenerator(ScriptedBackend([answer]))
    d = Replanner(domain, gen).decide(not_found(), "Put an apple on the table", PLAN, PLAN,
                                      memory_with_closed_fridge(vocab), ENV)
    assert d.source == "rule" and d.verdict == "revise" and d.rejected
    assert d.raw == answer


def test_model_keep_at_checkpoint_is_overridden_only_by_evidence(domain, vocab):
    gen = ReplanGenerator(ScriptedBackend(["KEEP"]))
    done = Trigger(SUBTASK_DONE, 0, PLAN[0], "completed")
    d = Replanner(domain, gen).decide(done, "Put an apple on the table", PLAN, PLAN, memory_with_closed_fridge(vocab),
                                      ENV)
    assert d.verdict == "keep" and d.source == "scripted"
    wrong = (PLAN[0], Step("PutObject", ("Apple", "CounterTop")))
    d = Replanner(domain, gen).decide(done, "Put an apple on the table", wrong, wrong,
                                      memory_with_closed_fridge(vocab), ENV)
    assert d.verdict == "revise" and d.source == "rule" and "overridden" in d.rejected[0]


def test_revision_budget(domain, vocab):
    rp = Replanner(domain, max_replans=1)
    rp.decide(not_found(), "Put an apple on the table", PLAN, PLAN, memory_with_closed_fridge(vocab), ENV)
    d = rp.decide(not_found(), "Put an apple on the table", PLAN, PLAN, memory_with_closed_fridge(vocab), ENV)
    assert d.verdict == "give_up" and d.source == "budget"


def test_revision_grammar_compiles_and_continues_the_task_graph(domain):
    xgr = pytest.importorskip("xgrammar")
    g = revision_grammar(domain, ENV, "PickupObject")
    assert g.startswith('root ::= "KEEP" | "REVISE "')
    assert "step_PutObject after_PutObject" in g.splitlines()[1]
    assert "step_PickupObject" not in g.splitlines()[1]  # PickupObject cannot follow PickupObject (one hand)
    xgr.Grammar.from_ebnf(g)
    xgr.Grammar.from_ebnf(revision_grammar(domain, ENV, None))
