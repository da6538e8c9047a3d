"""The TRL-facing reward functions, the ablation rows, the compiled reward spec, and agreement with the
straightforward reference implementation of bench/rewards.py on perturbed dataset completions."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

from compiler.backends.rewards import write_reward_files
from graphthink.domain import load_domain
from graphthink.rewards import ABLATIONS, RewardScorer, ablation_settings, reward_functions
from gtdomain.rewards import REWARD_SPEC_FILE, reward_spec

ROOT = Path(__file__).resolve().parents[2]
ENV = {"obj": ["Potato", "Knife"], "rec": ["CounterTop", "Microwave"], "mov": ["Bowl"], "spec": ["Microwave"]}
GT = ["PickupObject(Potato)", "HeatObject(Potato, Microwave)", "PutObject(Potato, CounterTop)"]


@pytest.fixture(scope="module")
def domain():
    return load_domain()


def _answer(steps):
    return f"<think>t</think><answer>{json.dumps({'high_level': steps})}</answer>"


def _bench():
    spec = importlib.util.spec_from_file_location("bench_rewards", ROOT / "bench" / "rewards.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize(("ablation", "names"), [
    (None, ["r_fmt", "r_node", "r_edge", "r_inst"]),
    ("no_graph_reward", ["r_fmt", "r_inst"]),
    ("no_node", ["r_fmt", "r_edge", "r_inst"]),
    ("no_edge", ["r_fmt", "r_node", "r_inst"]),
    ("no_inst", ["r_fmt", "r_node", "r_edge"]),
    ("no_fmt", ["r_node", "r_edge", "r_inst"]),
    ("no_graph_prompt", ["r_fmt", "r_node", "r_edge", "r_inst"]),
    ("critical_only", ["r_fmt", "r_node", "r_edge", "r_inst"]),
    ("gt_only", ["r_fmt", "r_node", "r_edge", "r_inst"]),
])
def test_ablation_rows_select_the_reward_functions(domain, ablation, names):
    funcs = reward_functions(domain, ablation)
    assert list(funcs) == names
    assert [f.__name__ for f in funcs.values()] == names


def test_every_paper_row_has_an_ablation():
    labels = {ablation_settings(a)["label"] for a in ABLATIONS}
    assert labels == {"w/o R_node + R_edge", "w/o R_node", "w/o R_edge", "w/o R_inst", "w/o R_format",
                      "w/o Task-Graph Prompt", "Critical-only R_inst", "GT-only R_inst"}
    assert ablation_settings("no_graph_prompt")["prompt"] == "zero_shot"
    assert ablation_settings(None)["prompt"] == "task_graph"
    with pytest.raises(ValueError, match="unknown ablation"):
        ablation_settings("no_everything")


def test_inst_ablations_change_the_inst_function(domain):
    covered = [_answer(["GotoLocation(CounterTop)", *GT])]
    crit = ["HeatObject(Potato, _)", "PutObject(Potato, CounterTop)"]
    kw = {"env_objects": [ENV], "gt_plan": [GT], "critical": [crit]}
    assert reward_functions(domain)["r_inst"](prompts=["p"], completions=covered, **kw) == [0.5]
    assert reward_functions(domain, "critical_only")["r_inst"](prompts=["p"], completions=covered, **kw) == [1.0]
    assert reward_functions(domain, "gt_only")["r_inst"](prompts=["p"], completions=covered, **kw) == [0.0]


def test_goal_mode_reads_the_dataset_goal_column(domain):
    """`inst_mode="goal"` through the TRL path: grpo_dataset writes the rows' goals as a column, and a plan that
    reaches the goal other than the GT plan scores 1.0 (0.5 without the mode)."""
    from graphthink.training.data import grpo_dataset

    goal = [{"predicate": "hot", "args": ["Potato"], "count": 1, "positive": True},
            {"predicate": "in", "args": ["Potato", "CounterTop"], "count": 1, "positive": True}]
    row = {"instruction": "Heat a potato and put it on the counter.", "env_objects": ENV, "gt_plan": GT,
           "critical": ["HeatObject(Potato, _)", "PutObject(Potato, CounterTop)"], "goal": goal}
    ds = grpo_dataset(domain, [row], strategy="compact")
    assert json.loads(ds[0]["goal"]) == goal
    other = [_answer(["PickupObject(Potato)", "HeatObject(Potato, Microwave)", "PutObject(Potato, CounterTop)",
                      "PickupObject(Potato)", "PutObject(Potato, CounterTop)"])]
    kw = {k: [ds[0][k]] for k in ("env_objects", "gt_plan", "critical", "goal")}
    assert reward_functions(domain, inst_mode="goal")["r_inst"](prompts=["p"], completions=other, **kw) == [1.0]
    assert reward_functions(domain)["r_inst"](prompts=["p"], completions=other, **kw) == [0.5]


def test_goal_share_mode_credits_the_part_of_the_goal_a_plan_reaches(domain):
    """`inst_mode="goal_share"`: an executable plan short of the goal scores the share of its units that hold
    (`goal` gives it 0); reaching the goal scores 1.0; a plan that cannot run scores nothing."""
    goal = json.dumps([{"predicate": "hot", "args": ["Potato"], "count": 1, "positive": True},
                       {"predicate": "in", "args": ["Potato", "CounterTop"], "count": 1, "positive": True}])
    kw = {"env_objects": [ENV], "gt_plan": [GT], "critical": [None], "goal": [goal]}
    half = [_answer(["PickupObject(Potato)", "HeatObject(Potato, Microwave)"])]
    whole = [_answer(["PickupObject(Potato)", "HeatObject(Potato, Microwave)", "PutObject(Potato, CounterTop)"])]
    broken = [_answer(["HeatObject(Potato, Microwave)", "PutObject(Potato, CounterTop)"])]
    share, binary = reward_functions(domain, inst_mode="goal_share")["r_inst"], \
        reward_functions(domain, inst_mode="goal")["r_inst"]
    assert share(prompts=["p"], completions=half, **kw) == [0.5]
    assert binary(prompts=["p"], completions=half, **kw) == [0.0]
    assert share(prompts=["p"], completions=whole, **kw) == [1.0]
    assert share(prompts=["p"], completions=broken, **kw) == [0.0]


def test_trl_signature_batch_and_conversational(domain):
    """TRL passes prompts, completions, completion_ids, every dataset column and its own extras as keywords."""
    funcs = reward_functions(domain)
    completions = [[{"role": "assistant", "content": _answer(GT)}], [{"role": "assistant", "content": "no"}],
                   [{"role": "assistant", "content": _answer(["PickupObject(Potato)", "PickupObject(Knife)"])}]]
    prompts = [[{"role": "user", "content": "plan"}]] * 3
    kw = {"env_objects": [json.dumps(ENV)] * 3, "gt_plan": [GT] * 3, "critical": [None] * 3,
          "task_type": ["pick_heat_then_place_in_recep"] * 3, "completion_ids": [[1], [2], [3]],
          "trainer_state": object(), "log_extra": lambda *a: None, "log_metric": lambda *a: None, "id": ["a", "b", "c"]}
    got = {name: f(prompts=prompts, completions=completions, **kw) for name, f in funcs.items()}
    assert got == {"r_fmt": [1.0, 0.0, 1.0], "r_node": [1.0, 0.0, 1.0], "r_edge": [1.0, 0.0, 0.0],
                   "r_inst": [1.0, 0.0, 0.0]}
    assert all(isinstance(v, float) for vals in got.values() for v in vals)


def test_batches_do_not_leak_into_each_other(domain):
    f = reward_functions(domain)["r_edge"]
    a = f(completions=[_answer(GT)], env_objects=[ENV], gt_plan=[GT])
    b = f(completions=[_answer(GT[::-1])], env_objects=[ENV], gt_plan=[GT])
    assert (a, b) == ([1.0], [0.0])
    same = [_answer(GT)]
    assert f(completions=same, env_objects=[ENV], gt_plan=[GT]) == f(completions=same, env_objects=[ENV],
                                                                      gt_plan=[GT]) == [1.0]


def test_missing_env_objects_column_is_a_clear_error(domain):
    with pytest.raises(ValueError, match="env_objects"):
        reward_functions(domain)["r_node"](completions=["x"], gt_plan=[GT])


def test_reward_spec_matches_the_domain(domain, tmp_path):
    spec = reward_spec(domain)
    json.dumps(spec)
    assert {tuple(e) for e in spec["edges"]} == set(domain.edge_set)
    assert spec["subtasks"]["HeatObject"]["params"][1] == {"name": "s", "classes": ["spec"], "default": "Microwave"}
    assert spec["tasks"]["pick_heat_then_place_in_recep"]["critical"] == [
        {"subtask": "HeatObject", "args": ["$o", "_"]}, {"subtask": "PutObject", "args": ["$o", "$r"]}]
    assert spec["weights"] == {"policy": "renormalised_present",
                               "classes": ["obj", "rec", "mov", "spec", "heatable", "coolable", "cleanable", "knife"]}
    assert write_reward_files(domain, tmp_path / "build") == [REWARD_SPEC_FILE]
    assert json.loads((tmp_path / "build" / REWARD_SPEC_FILE).read_text()) == spec
    assert [p.name for p in (tmp_path / "build").iterdir()] == [REWARD_SPEC_FILE]  # no temp file left
    assert RewardScorer(domain, spec=spec).score_one(_answer(GT), ENV, GT).total == 4.0


def test_compiler_backend_does_not_import_graphthink():
    code = ("import sys, compiler.backends.rewards, gtdomain.rewards as r; from compiler import compile_file; "
            "r.reward_spec(compile_file('domains/alfred.gt')); "
            "sys.exit(any(m.split('.')[0] == 'graphthink' for m in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT).returncode == 0


def test_fast_scorer_agrees_with_the_reference_on_perturbed_rows(domain, alfred_rows):
    bench = _bench()
    rows = alfred_rows["train"]
    corpus = bench.make_corpus(rows, 800, seed=3)
    graph = bench.task_graph(domain)
    scorer = RewardScorer(domain)
    comps = [c for c, _ in corpus]
    fast = scorer.score_batch(comps, [r["env_objects"] for _, r in corpus], [r["gt_plan"] for _, r in corpus],
                              [r["critical"] if i % 2 else None for i, (_, r) in enumerate(corpus)],
                              [r["task_type"] for _, r in corpus])
    ref = [bench.reference_rewards(domain, graph, c, r["env_objects"], r["gt_plan"],
                                   r["critical"] if i % 2 else None, r["task_type"])
           for i, (c, r) in enumerate(corpus)]
    assert fast == ref
    kinds = {k: [sum(fast[i]) for i in range(len(fast)) if i % 4 == j] for j, k in enumerate(bench.KINDS)}
    assert min(kinds["valid"]) >= 3.0  # valid plans: format, nodes, edges, and at least critical coverage
    assert max(kinds["malformed"]) < 4.0
    assert any(v < 3.0 for v in kinds["wrong_object"])


def test_completion_prefix_is_put_back_before_scoring(domain):
    """With an assistant prefill ("<think>" in the prompt), TRL's completion lacks it; the rewards restore it."""
    body = "plan</think><answer>" + json.dumps({"high_level": GT}) + "</answer>"
    kw = {"env_objects": [ENV], "gt_plan": [GT]}
    plain = reward_functions(domain)
    prefixed = reward_functions(domain, completion_prefix="<think>")
    assert plain["r_fmt"](completions=[body], **kw) == [0.0]
    assert prefixed["r_fmt"](completions=[body], **kw) == [1.0]
    assert [f(completions=[body], **kw) for f in prefixed.values()] == [[1.0]] * 4


def test_stop_text_reads_up_to_the_first_answer_close(domain):
    """The planner stops generating at </answer>; with stop_text the rewards read the completion that far."""
    text = _answer(GT) + " and then some more text </answer> <answer>{}</answer>"
    kw = {"env_objects": [ENV], "gt_plan": [GT]}
    # unstopped, the contract's regex runs on to the last </answer>: the "answer" is not JSON
    assert reward_functions(domain)["r_fmt"](completions=[text], **kw) == [0.5]
    stopped = reward_functions(domain, stop_text="</answer>")
    assert [f(completions=[text], **kw) for f in stopped.values()] == [[1.0]] * 4
    assert stopped["r_fmt"](completions=["<think>x</think><answer>{"], **kw) == [0.0]  # no stop text: as is
