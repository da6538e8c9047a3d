"""Benchmark: R_total completions/s of graphthink.rewards vs a straightforward implementation, same run.

    python bench/rewards.py [--dataset ROWS.jsonl] [--n 10000] [--out bench/results/rewards.md]

Completions are made from dataset rows by perturbing their GT plans (valid, wrong object, broken edge,
malformed), with think texts of varying length. The straightforward reference re-parses with json.loads, builds
per-completion sets and checks every adjacent pair with networkx's DiGraph.has_edge. Both must agree on every
completion; the script pins itself to one core and measures CPU time of this process (time.process_time),
so other load on a shared machine does not count against either implementation.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import random
import re
import sys
import time
from pathlib import Path

import networkx as nx

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from compiler.atomic import write_file  # noqa: E402
from graphthink.plan import MAX_COMPLETION_CHARS, Step, _step_from, completion_text  # noqa: E402
from graphthink.rewards import RewardScorer  # noqa: E402
from graphthink.semantics import bind, canonical  # noqa: E402
from gtdomain.ir import Domain  # noqa: E402

_XML = re.compile(r"^\s*<think>(?P<think>.*?)</think>\s*<answer>(?P<answer>.*?)</answer>\s*$", re.DOTALL)
_ANSWER = re.compile(r"<answer>(?P<answer>.*?)</answer>", re.DOTALL)

_DEFAULTS = re.compile(r"^(HeatObject\(\w+), Microwave\)$|^(CoolObject\(\w+), Fridge\)$"
                       r"|^(CleanObject\(\w+), SinkBasin\)$")  # steps whose last argument is the default
KINDS = ("valid", "wrong_object", "broken_edge", "malformed")
THINKS = ("", "Pick it up first.", "The object must be held before it can be heated, cooled, cleaned or placed; "
          "the receptacle is in the environment list, so go there and put it down.",
          "Step by step: " + "find the object, pick it up, carry it to the target, put it down. " * 4)


# ---------------------------------------------------------------- the straightforward reference

def reference_rewards(domain: Domain, graph: nx.DiGraph, completion, env: dict, gt_plan: list,
                      critical: list | None, task_type: str | None) -> tuple[float, float, float, float]:
    """The four rewards computed plainly: no caches, networkx for the edges."""
    text = completion_text(completion)[:MAX_COMPLETION_CHARS]
    m = _XML.match(text)
    xml = m is not None
    if not xml:
        m = _ANSWER.search(text)
        if m is None:
            return 0.0, 0.0, 0.0, 0.0
    try:
        data = json.loads(m.group("answer"))
    except (ValueError, RecursionError):
        return (0.5 if xml else 0.0), 0.0, 0.0, 0.0
    if not isinstance(data, dict) or "high_level" not in data:
        return (0.5 if xml else 0.0), 0.0, 0.0, 0.0
    fmt = 1.0 if xml else 0.0
    items = data["high_level"]
    if not isinstance(items, list) or not items:
        return fmt, 0.0, 0.0, 0.0
    steps = [Step.parse(i) if isinstance(i, str) else _step_from(i) for i in items]
    nodes = [s is not None and bind(domain, s).ok for s in steps]
    canon = [canonical(domain, s) if ok else s for s, ok in zip(steps, nodes, strict=True)]

    edge = 1.0 if nodes[0] else 0.0
    for t in range(len(steps) - 1):
        if not (nodes[t] and nodes[t + 1] and graph.has_edge(steps[t].action, steps[t + 1].action)):
            edge = 0.0

    env_sets = {c: set(v or ()) for c, v in env.items()}
    members = {mc.name: set(mc.members) for mc in domain.metaclasses}
    objects: dict[str, dict[str, bool]] = {}
    for step, ok in zip(canon, nodes, strict=True):
        if not ok:
            continue
        for prm, arg in zip(domain.subtask_by_name[step.action].params, step.args, strict=True):
            in_env = [c for c in prm.classes if arg in env_sets.get(c, set())]
            cls = in_env[0] if in_env else next((c for c in prm.classes if arg in members.get(c, set())),
                                                prm.classes[0])
            objects.setdefault(cls, {})[arg] = bool(in_env)
    node = math.fsum(sum(v.values()) / len(v) for v in objects.values()) / len(objects) if objects else 0.0

    gt = [canonical(domain, s) for s in (Step.parse(g) if isinstance(g, str) else _step_from(g) for g in gt_plan)]
    plan_keys = [(s.action, *s.args) if s is not None else None for s in canon]
    node_keys = [k for k, ok in zip(plan_keys, nodes, strict=True) if ok]
    if critical is None:
        task = domain.task_by_name.get(task_type or "")
        patterns = []
        for c in task.critical if task else ():
            match = next((g for g in gt if g.action == c.subtask), None)
            if match is not None:
                patterns.append((c.subtask, [None if a.kind == "any" else v for a, v in zip(c.args, match.args,
                                                                                          strict=False)]))
    else:
        patterns = [(s.action, [None if a in ("_", "*") else a for a in s.args])
                    for s in (Step.parse(c) for c in critical) if s is not None]
    covered = bool(patterns) and all(
        any(k[0] == action and all(a is None or (i + 1 < len(k) and k[i + 1] == a)
                                                     for i, a in enumerate(args)) for k in node_keys)
        for action, args in patterns)
    exact = plan_keys == [(g.action, *g.args) for g in gt]
    inst = 1.0 if exact else (0.5 if covered else 0.0)
    return fmt, node, edge, inst


def task_graph(domain: Domain) -> nx.DiGraph:
    g = nx.DiGraph()
    g.add_nodes_from(s.name for s in domain.subtasks)
    g.add_edges_from((e.source, e.target) for e in domain.edges)
    return g


# ---------------------------------------------------------------- realistic completions

def _answer(steps: list[str], think: str) -> str:
    return f"<think>{think}</think><answer>{json.dumps({'high_level': steps})}</answer>"


def perturb(row: dict, kind: str, rng: random.Random, all_objects: list[str]) -> str:
    steps = list(row["gt_plan"])
    think = rng.choice(THINKS)
    if kind == "valid":
        if rng.random() < 0.3:  # defaults left out
            steps = [_DEFAULTS.sub(lambda m: next(g for g in m.groups() if g) + ")", s) for s in steps]
        if rng.random() < 0.3:
            steps.insert(rng.randrange(len(steps) + 1), f"GotoLocation({rng.choice(row['env_objects']['rec'])})")
        return _answer(steps, think)
    if kind == "wrong_object":
        present = {o for v in row["env_objects"].values() for o in v}
        absent = [o for o in all_objects if o not in present] or ["Banana"]
        i = rng.randrange(len(steps))
        args = steps[i][steps[i].index("(") + 1:-1].split(", ")
        args[rng.randrange(len(args))] = rng.choice(absent)
        steps[i] = f"{steps[i].split('(')[0]}({', '.join(args)})"
        return _answer(steps, think)
    if kind == "broken_edge":
        r = rng.random()
        if r < 0.4 and len(steps) > 1:
            i = rng.randrange(len(steps) - 1)
            steps[i], steps[i + 1] = steps[i + 1], steps[i]
        elif r < 0.7:
            i = rng.randrange(len(steps))
            steps.insert(i, steps[i])
        else:
            steps.insert(rng.randrange(len(steps) + 1), rng.choice(["Walk(Kitchen)", "PutObject(Apple)",
                                                                     "take the knife", "SliceObject()"]))
        return _answer(steps, think)
    text = _answer(steps, think)
    r = rng.random()
    if r < 0.25:
        return text[: rng.randrange(10, len(text))]  # truncated
    if r < 0.5:
        return text.replace("</think>", "")
    if r < 0.7:
        return f"<think>{think}</think><answer>" + ", ".join(steps) + "</answer>"  # not JSON
    if r < 0.85:
        return "Here is the plan: " + ", ".join(steps)
    return text + " I hope this helps!"


def make_corpus(rows: list[dict], n: int, seed: int = 0) -> list[tuple[str, dict]]:
    rng = random.Random(seed)
    all_objects = sorted({o for r in rows for v in r["env_objects"].values() for o in v} | {"Banana", "Lemon"})
    out = []
    for i in range(n):
        row = rows[rng.randrange(len(rows))]
        out.append((perturb(row, KINDS[i % len(KINDS)], rng, all_objects), row))
    return out


def _rows(path: str | None) -> tuple[list[dict], str]:
    from graphthink.training.data import load_rows

    candidates = [path] if path else [str(ROOT / "data/generated/alfred_train.jsonl")]
    for c in candidates:
        if c and Path(c).is_file():
            p = Path(c).resolve()
            return load_rows(p), str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else str(p)
    from graphthink.datasets.generators import generate, spec_for

    return [r.model_dump() for r in generate(spec_for("train"), 200)], "train rows generated in this run"


def main(argv: list[str] | None = None) -> int:
    from graphthink.domain import load_domain

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dataset", default=None)
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument("--out", default=str(ROOT / "bench/results/rewards.md"))
    args = ap.parse_args(argv)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    domain = load_domain()
    rows, source = _rows(args.dataset)
    corpus = make_corpus(rows, args.n)
    comps = [c for c, _ in corpus]
    envs = [r["env_objects"] for _, r in corpus]
    gts = [r["gt_plan"] for _, r in corpus]
    crits = [r.get("critical") for _, r in corpus]
    types = [r.get("task_type") for _, r in corpus]

    graph = task_graph(domain)
    cols = list(zip(comps, envs, gts, crits, types, strict=True))

    def timed(fn, repeats: int = 3):
        """(result of the last run, median CPU seconds over `repeats` runs)."""
        times, out = [], None
        for _ in range(repeats):
            t0 = time.process_time()
            out = fn()
            times.append(time.process_time() - t0)
        return out, sorted(times)[len(times) // 2]

    ref, t_ref = timed(lambda: [reference_rewards(domain, graph, c, e, g, k, t) for c, e, g, k, t in cols])
    cold_scorers = [RewardScorer(domain) for _ in range(3)]
    cold, t_cold = timed(lambda: cold_scorers.pop().score_batch(comps, envs, gts, crits, types))
    scorer = RewardScorer(domain)
    scorer.score_batch(comps, envs, gts, crits, types)
    # new lists each run, so the batch memo never answers: every completion is parsed and scored again
    warm, t_warm = timed(lambda: scorer.score_batch(list(comps), list(envs), list(gts), list(crits), list(types)))
    mismatches = sum(abs(a - b) > 1e-12 for x, y in zip(ref, cold, strict=True) for a, b in zip(x, y, strict=True))
    assert cold == warm, "warm pass differs from cold pass"

    rate = lambda t: args.n / t  # noqa: E731
    distinct = {m.group(1) for m in (re.search(r'"high_level": (\[.*?\])', c) for c in comps) if m}
    totals = [sum(x) for x in cold]
    by_kind = {k: sum(totals[i] for i in range(len(totals)) if KINDS[i % len(KINDS)] == k) / (args.n / len(KINDS))
               for k in KINDS}
    lines = [
        "# Reward scoring throughput (R_total)",
        "",
        f"Command: `python bench/rewards.py --n {args.n}`  ",
        f"Machine: this CPU ({platform.processor() or platform.machine()}, 2 cores shared), pinned to one core; "
        f"Python {platform.python_version()}.  ",
        f"Completions: {args.n} made from {len(rows)} rows of {source} "
        f"({', '.join(KINDS)}: {args.n // len(KINDS)} each).",
        "",
        "CPU seconds are the median of 3 runs each.",
        "",
        "| implementation | CPU seconds | completions/s | vs reference |",
        "| --- | ---: | ---: | ---: |",
        f"| reference (json.loads + networkx has_edge, no caches) | {t_ref:.3f} | {rate(t_ref):,.0f} | 1.0x |",
        f"| graphthink.rewards, cold caches | {t_cold:.3f} | {rate(t_cold):,.0f} | {t_ref / t_cold:.1f}x |",
        f"| graphthink.rewards, warm step/env caches | {t_warm:.3f} | {rate(t_warm):,.0f} | {t_ref / t_warm:.1f}x |",
        "",
        f"Agreement with the reference: {4 * args.n - mismatches} / {4 * args.n} component values equal "
        f"({mismatches} mismatches).  ",
        f"Distinct plans (answer step lists) in the corpus: {len(distinct)} of {args.n}; the warm pass reuses the "
        "per-step, per-plan, per-environment and per-row caches that a training run keeps across steps, the cold "
        "pass starts from empty caches.  ",
        "Mean R_total by kind: " + ", ".join(f"{k} {v:.2f}" for k, v in by_kind.items()) + ".  ",
        "Target: >= 50,000 completions/s on one core.",
        "",
    ]
    report = "\n".join(lines)
    print(report)
    write_file(args.out, report)
    return 1 if mismatches else 0


if __name__ == "__main__":
    sys.exit(main())
