"""Retrieve and rerank (graphthink.planner.rerank): the candidates are solved tasks' plans that verify in the
scene, and the model's own likelihood chooses between them and its plan."""

from __future__ import annotations

from pathlib import Path

import pytest

from graphthink.plan import Step, format_answer
from graphthink.planner.backends import ScriptedBackend
from graphthink.planner.prompting import Example
from graphthink.planner.rerank import Reranker

ROOT = Path(__file__).resolve().parents[2]
VH_PLANNER = ROOT / "models" / "graphthink-virtualhome-135m"
ENV = {"room": ["home_office"], "thing": ["chair", "computer", "keyboard", "mouse"], "grabbable": ["mouse"],
       "switchable": ["computer"], "sittable": ["chair"], "lookable": ["computer"]}
BROWSE = ("Walk(home_office)", "Sit(chair)", "SwitchOn(computer)", "PickUp(mouse)", "LookAt(computer)")
EXAMPLES = [Example("Browse internet. I sit at the computer, grab the mouse and look at the screen.", BROWSE),
            Example("Browse internet. I sit at the computer and look at the screen.", BROWSE),  # the same plan
            Example("Browse internet. I grab the television.", ("Walk(home_office)", "PickUp(television)")),
            Example("Work. I switch on the computer.", ("Walk(home_office)", "SwitchOn(computer)"))]


@pytest.fixture(scope="module")
def vh():
    from graphthink.domain import load_domain

    return load_domain(ROOT / "domains" / "virtualhome.gt")


class ScoringScript(ScriptedBackend):
    """Test double for the planner's plumbing: scripted outputs, and scores looked up per answer text."""

    def __init__(self, outputs, scores: dict[str, float]):
        super().__init__(outputs)
        self.scores, self.scored = scores, []

    def score(self, prompt, answers):
        self.scored.append(list(answers))
        return [self.scores.get(a, -100.0) for a in answers]


def _answer(steps) -> str:
    return format_answer([Step.parse(s) for s in steps])


def test_candidates_are_distinct_plans_that_verify_most_similar_first(vh):
    found = Reranker(EXAMPLES, k=4).candidates(vh, "Browse internet. Grab the mouse, look at the screen.", ENV)
    texts = [tuple(s.text() for s in c) for c in found]
    assert texts[0] == BROWSE and texts.count(BROWSE) == 1  # one candidate per distinct plan
    assert ("Walk(home_office)", "PickUp(television)") not in texts  # no television in the scene: fails to verify
    assert texts == [BROWSE, ("Walk(home_office)", "SwitchOn(computer)")]
    assert len(Reranker(EXAMPLES, k=1).candidates(vh, "Browse internet. Grab the mouse.", ENV)) == 1


def test_bad_reranker_settings_are_refused():
    with pytest.raises(ValueError, match="at least 1"):
        Reranker(EXAMPLES, k=0)
    with pytest.raises(ValueError, match="solved tasks"):
        Reranker([], k=3)


def test_the_planner_takes_a_retrieved_plan_only_when_the_model_scores_it_higher(vh):
    from graphthink.planner import Planner

    own = ("Walk(home_office)", "SwitchOn(computer)", "LookAt(computer)")
    for better, expect in (("retrieved", BROWSE), ("own", own)):
        scores = {_answer(BROWSE): -5.0, _answer(own): -8.0 if better == "retrieved" else -2.0}
        backend = ScoringScript([_answer(own)], scores)
        planner = Planner(vh, backend, strategy="compact", verify=False, rerank=Reranker(EXAMPLES, k=4))
        res = planner.plan("Browse internet. Grab the mouse, look at the screen.", ENV)
        assert tuple(s.text() for s in res.plan) == expect and res.valid
        assert backend.scored[0][0] == _answer(own)  # the model's own plan is scored with the candidates
        assert (res.attempts[-1].source == "retrieved") == (better == "retrieved") and res.graph_ok


def test_reranking_needs_a_scoring_backend(vh):
    from graphthink.planner import Planner

    with pytest.raises(ValueError, match="scores answers"):
        Planner(vh, ScriptedBackend(["x"]), rerank=Reranker(EXAMPLES))


@pytest.mark.slow
@pytest.mark.skipif(not (VH_PLANNER / "adapter_config.json").is_file(), reason="no VirtualHome planner in models/")
def test_the_trained_model_scores_its_own_plan_above_a_wrong_one(vh):
    """The real scorer: the VirtualHome planner finds its greedy plan more likely than the same steps reversed,
    and the log-probabilities are those of a distribution (negative, finite) and of one full forward each."""
    from graphthink.planner import Planner, TransformersBackend
    from graphthink.planner.prompting import PromptBuilder

    # float32: on a CPU with bf16 units `auto` decodes in bf16 (int8 weights for short passes), whose rounding
    # moves a score by ~0.2 nats between the cached and the full forward; the cache arithmetic is what is checked
    backend = TransformersBackend(str(VH_PLANNER), threads=2, dtype="float32")
    instruction = "Browse internet. I sit at the computer, switch it on and look at the screen."
    own = Planner(vh, backend, strategy="compact", state_aware=True, verify=False).plan(instruction, ENV).plan
    assert own
    prompt = PromptBuilder(vh, "compact").build(instruction, ENV)
    mine, reversed_ = backend.score(prompt, [format_answer(own), format_answer(own[::-1])])
    assert -1e4 < reversed_ < mine < 0
    # the answers' shared beginning runs once and each answer's tail on the cache cut back after it: the same
    # numbers as one full forward of prompt + answer each (the first answer twice: the cut leaves no trace)
    answers = [format_answer(own), format_answer(own[::-1]), format_answer(own[:1]), format_answer(own)]
    full = backend.score_each(prompt, answers)
    assert backend.score(prompt, answers) == pytest.approx(full, abs=0.05)
    assert backend.score(prompt, []) == []
