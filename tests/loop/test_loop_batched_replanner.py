"""The LLM replanner batched over episodes: the same traces as one episode at a time, requests really batched,
errors raised without hanging the other episodes."""

from __future__ import annotations

import json
import re

import pytest

from graphthink.domain import load_domain
from graphthink.loop import ablation, run_episode
from graphthink.memory.vocab import Vocabulary
from graphthink.planner.backends import ScriptedBackend
from graphthink.replanning.backends import ReplanGenerator, length_groups
from graphthink.replanning.batching import LockstepBatcher, run_lockstep
from graphthink.replanning.mismatch import mismatch_tasks
from graphthink.replanning.replanner import Replanner


@pytest.fixture(scope="module")
def domain():
    return load_domain()


@pytest.fixture(scope="module")
def episodes():
    return mismatch_tasks(2)


def answer(messages) -> str:
    """A deterministic model: at a checkpoint it rewrites the remaining plan as a revision, after an error KEEP
    (which the rules overrule)."""
    prompt = messages[-1]["content"]
    rest = re.search(r"^Remaining plan: \[(.*)\]$", prompt, re.M).group(1)
    if "(subtask completed)" in prompt and rest:
        steps = re.findall(r"\w+\([^)]*\)", rest)
        return "REVISE <think></think><answer>" + json.dumps({"high_level": steps}) + "</answer>"
    return "KEEP"


def traces(domain, episodes, batch_size):
    backend = ScriptedBackend(answer)
    gen = ReplanGenerator(backend)
    vocab = Vocabulary(domain)

    def job(ep):
        return lambda g: run_episode(domain, vocab, ep, Replanner(domain, g), ablation("full")).to_json()

    jobs = [job(ep) for ep in episodes]
    out = run_lockstep(jobs, gen, batch_size) if batch_size > 1 else [j(gen) for j in jobs]
    return out, backend


def test_batched_episodes_give_the_one_by_one_traces(domain, episodes):
    alone, one_by_one = traces(domain, episodes, 1)
    together, batched = traces(domain, episodes, 5)
    assert together == alone
    assert sorted(map(str, batched.prompts)) == sorted(map(str, one_by_one.prompts))
    assert any(t["replans"] for t in alone) and any(d["decision"]["source"] == "scripted"
                                                    for t in alone for d in t["subtasks"] if d.get("decision"))


def test_requests_wait_for_every_live_episode(domain, episodes):
    calls: list[int] = []

    class Counting(ScriptedBackend):
        def generate(self, prompts, *args, **kwargs):
            calls.append(len(prompts))
            return super().generate(prompts, *args, **kwargs)

    gen = ReplanGenerator(Counting(answer), length_slack=None)  # one backend call per batch
    vocab = Vocabulary(domain)
    jobs = [lambda g, ep=ep: run_episode(domain, vocab, ep, Replanner(domain, g), ablation("full"))
            for ep in episodes]
    run_lockstep(jobs, gen, len(jobs))
    assert calls[0] == len(jobs)  # every episode's first checkpoint in one generation
    assert max(calls) > 1 and sum(calls) == len(gen.backend.prompts)


def test_a_batch_is_sent_in_groups_of_similar_length_and_answered_in_order():
    assert length_groups([300, 610, 250, 320, 600], 1.2) == [[2, 0], [3], [4, 1]]
    assert length_groups([5, 5, 5], 1.0) == [[0, 1, 2]] and length_groups([], 1.2) == []
    sizes: list[int] = []

    class Echo(ScriptedBackend):
        def generate(self, prompts, *args, **kwargs):
            sizes.append(len(prompts))
            return super().generate(prompts, *args, **kwargs)

    prompts = ["a" * 300, "b" * 610, "c" * 250, "d" * 600]
    gen = ReplanGenerator(Echo(lambda messages: messages[-1]["content"][0]))
    assert gen.generate_many(prompts, [None] * 4) == ["a", "b", "c", "d"] and sorted(sizes) == [2, 2]
    with pytest.raises(ValueError, match="length_slack must be at least 1"):
        ReplanGenerator(Echo(["KEEP"]), length_slack=0.5)


def test_a_generator_error_reaches_every_waiting_episode():
    class Broken:
        name, constrained = "broken", False

        def generate_many(self, prompts, grammars):
            raise RuntimeError("backend down")

    batcher = LockstepBatcher(Broken(), 1)
    with pytest.raises(RuntimeError, match="backend down"):
        batcher.ask(0, "p", None)
    jobs = [lambda g: g.generate("p")] * 3
    with pytest.raises(RuntimeError, match="backend down"):
        run_lockstep(jobs, Broken(), 3)


def test_a_failing_episode_does_not_hang_the_others():
    class Echo:
        name, constrained = "echo", False

        def generate_many(self, prompts, grammars):
            return [p.upper() for p in prompts]

    def bad(g):
        raise ValueError("episode broke")

    jobs = [lambda g: g.generate("a") + g.generate("b"), bad, lambda g: g.generate("c")]
    with pytest.raises(ValueError, match="episode broke"):
        run_lockstep(jobs, Echo(), 3)
    assert run_lockstep(jobs[::2], Echo(), 2) == ["AB", "C"]
    with pytest.raises(ValueError, match="at least 1"):
        run_lockstep(jobs, Echo(), 0)


def test_run_ablation_batches_the_llm_replanner(domain):
    from types import SimpleNamespace

    from graphthink.datasets import generate, spec_for
    from graphthink.eval.closed_loop import run_ablation

    rows = list(generate(spec_for("valid_unseen"), n=4, seed=0, progress=False))
    plans = [SimpleNamespace(plan=[s.text() for s in r.plan_steps()]) for r in rows]
    gen = ReplanGenerator(ScriptedBackend(answer))
    alone = run_ablation(domain, rows, plans, "full", gen, progress=False)
    batched = ReplanGenerator(ScriptedBackend(answer))
    assert run_ablation(domain, rows, plans, "full", batched, progress=False, batch_size=4) == alone
    assert len(batched.backend.prompts) == len(gen.backend.prompts) > len(rows)


def test_loop_runs_count_who_decided(domain):
    from types import SimpleNamespace

    from graphthink.datasets import generate, spec_for
    from graphthink.eval.closed_loop import run_ablation, summarize_loop

    rows = list(generate(spec_for("valid_unseen"), n=2, seed=0, progress=False))
    plans = [SimpleNamespace(plan=[s.text() for s in r.plan_steps()]) for r in rows]
    llm = summarize_loop(run_ablation(domain, rows, plans, "full", ReplanGenerator(ScriptedBackend(["KEEP"])),
                                      progress=False))["decisions"]
    rule = summarize_loop(run_ablation(domain, rows, plans, "full", None, progress=False))["decisions"]
    # the model's KEEP decides every checkpoint the rules kept; after an error KEEP is refused and the rules revise
    assert llm == {"scripted:keep": rule["rule:keep"], "rule:revise": rule["rule:revise"]}
    assert rule["rule:keep"] >= sum(len(r.plan_steps()) for r in rows) and rule["rule:revise"] >= 1
