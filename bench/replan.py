"""The paper's closed-loop ablations (Table tab:ablation_GraphThink) on the replanning benchmark set.

Tasks: graphthink.replanning.mismatch (hidden / absent / misaligned / noise; the first plan goes wrong in ways
only the world reveals). Every configuration runs the same tasks in one process:

- rows full, no_replan, no_replan_low, no_replan_high, no_memory: decisions by the rule-based replanner
  (task graph + scene graph) on all tasks;
- with --llm N: on the first N tasks of each category, the full system with a model as the replanner (rule
  fallback; `--model`, as `graphthink run --model` takes it: default the shipped planner, `base` the untrained
  SmolLM2-135M, or an adapter directory such as a trained replanner's), unconstrained and graph-constrained, and
  the "replaced planner" row: the initial plan from that model's zero-shot planner instead of the
  task-graph-informed plan, with full replanning; the rule-based full system on the same subset is printed beside
  them. The model is loaded once.

    python bench/replan.py --n 60 [--llm 2] [--model DIR] [--out bench/results/replan.md]
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import platform
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

from compiler.atomic import write_file

os.environ.setdefault("HF_HUB_OFFLINE", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def _row(name, traces, seconds, extra=""):
    n = len(traces)
    by = collections.defaultdict(list)
    for t in traces:
        by[t.episode.split("-", 1)[0]].append(t.success)
    cats = " | ".join(f"{100 * sum(by[c]) / len(by[c]):.1f}" if by[c] else "-"
                      for c in ("hidden", "absent", "misaligned", "noise"))
    nodes = [len(t.scene_graph["nodes"]) for t in traces]
    return (f"| {name} | {n} | {100 * sum(t.success for t in traces) / n:.1f} | "
            f"{100 * statistics.mean(t.gc for t in traces):.1f} | {statistics.mean(t.replans for t in traces):.2f} | "
            f"{statistics.mean(t.steps for t in traces):.1f} | {cats} | {statistics.mean(nodes):.1f} / {max(nodes)} | "
            f"{1000 * seconds / n:.1f}{extra} |")


HEADER = ("| configuration | tasks | SR % | GC % | replans / task | low-level steps / task | SR hidden | SR absent "
          "| SR misaligned | SR noise | scene-graph nodes mean / max | ms / task |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|")


NOTES = [
    "Notes:",
    "- The first plans are wrong by construction (see `graphthink/replanning/mismatch.py`): `hidden` needs the "
    "error trigger (only the failed search reveals it), `misaligned` needs the subtask checkpoint (the plan runs "
    "without an error), `absent` is caught by either; the split of the SR drop between no_replan_low and "
    "no_replan_high follows from that mix.",
    "- `hidden` failures: a second object of the task (a Pot, a Bowl) hidden in one of several Cabinets; plan "
    "steps name types, so a revision cannot choose which cabinet to open.",
    "- `noise` depends on the noise draws; the executor-memory ablation changes the low-level steps more than SR "
    "on this set (the paper's memory effect is about two instances of one type).",
    "- The bundled 135M model unconstrained never produced a usable KEEP/REVISE (all decisions fell back to the "
    "rules); with the revision grammar its KEEPs are used, and a verified but goal-dropping REVISE can cost a task.",
]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=60, help="tasks per category (default 60: 240 tasks)")
    ap.add_argument("--llm", type=int, default=0, help="tasks per category for the LLM rows (0: none)")
    ap.add_argument("--model", default=None, help="the LLM rows' model (default: the shipped planner)")
    ap.add_argument("--out", type=Path, default=None, help="write the markdown report here (atomically)")
    args = ap.parse_args(argv)

    from tqdm import tqdm

    from graphthink.domain import load_domain
    from graphthink.loop import ABLATIONS, run_episode
    from graphthink.memory.vocab import Vocabulary
    from graphthink.replanning.mismatch import mismatch_tasks
    from graphthink.replanning.replanner import Replanner

    domain = load_domain()
    vocab = Vocabulary(domain)
    t0 = time.perf_counter()
    tasks = mismatch_tasks(args.n)
    gen_s = time.perf_counter() - t0
    lines = [HEADER]
    results = {}
    for name, cfg in ABLATIONS.items():
        t1 = time.perf_counter()
        traces = [run_episode(domain, vocab, ep, Replanner(domain), cfg)
                  for ep in tqdm(tasks, desc=name, leave=False, file=sys.stderr)]
        results[name] = traces
        lines.append(_row(name, traces, time.perf_counter() - t1))
        print(lines[-1], file=sys.stderr)
    full = {t.episode: t for t in results["full"]}
    sources = collections.Counter((d["source"], d["verdict"]) for t in results["full"] for s in t.subtasks
                                  if (d := s.decision))
    llm_lines, decisions = _llm_rows(args.llm, tasks, domain, vocab, full, args.model) if args.llm else ([], {})

    cmd = "python bench/replan.py " + " ".join(argv if argv is not None else sys.argv[1:])
    report = [
        "# Closed-loop replanning: the paper's ablations on tasks only the world reveals",
        "",
        f"Command: `{cmd}`  ",
        f"Machine: this CPU ({platform.processor() or platform.machine()}, {os.cpu_count()} cores, shared), "
        f"Python {platform.python_version()}; one run, all rows side by side.  ",
        f"Task set: {len(tasks)} tasks from `graphthink.replanning.mismatch` ({args.n} per category, generated in "
        f"{gen_s:.1f} s; every GT plan succeeds in the noiseless world).",
        "",
        "Rows: the full system and the paper's ablations; replanning decisions by the rule-based replanner "
        "(task graph + scene graph). SR/GC as ALFRED defines them (instance-level goal check of the world).",
        "",
        *lines,
        "",
        "Decisions of the full system (source, verdict): "
        + ", ".join(f"{s}/{v} {n}" for (s, v), n in sorted(sources.items())) + ".",
    ]
    if llm_lines:
        report += ["", f"## With a model (`--model {args.model or 'default'}`; first {args.llm} task(s) of each "
                   "category)", "",
                   "Replanner decisions by the model (rule fallback), unconstrained and with the revision grammar; "
                   "the replaced planner: the LLM zero-shot planner (graph-constrained, with verification) instead of "
                   "the first plan, rule replanner. Every decision of these rows is in `replan_llm_decisions.json`.",
                   "", HEADER, *llm_lines]
    report += ["", *NOTES]
    text = "\n".join(report) + "\n"
    print(text)
    if args.out is not None:
        write_file(args.out, text)
        if decisions:
            write_file(args.out.with_name(args.out.stem + "_llm_decisions.json"), json.dumps(decisions, indent=1))
    return 0


def _llm_rows(k, tasks, domain, vocab, full_rule, model):
    from tqdm import tqdm

    from graphthink.envs.alfred import AlfredWorld
    from graphthink.loop import ABLATIONS, run_episode
    from graphthink.planner import Planner
    from graphthink.planner.backends import make_backend
    from graphthink.replanning.backends import ReplanGenerator
    from graphthink.replanning.replanner import Replanner

    per = collections.defaultdict(list)
    for ep in tasks:
        if len(per[ep.category]) < k:
            per[ep.category].append(ep)
    subset = [ep for eps in per.values() for ep in eps]
    backend = make_backend(model=model)
    label = f"`{model}`" if model else "model"
    lines = [_row("full, rule replanner (same subset)", [full_rule[e.id] for e in subset], 0.0, " (see above)")]
    decisions: dict[str, list] = {}
    for constrained in (False, True):
        gen = ReplanGenerator(backend, constrained=constrained)
        t1 = time.perf_counter()
        traces = [run_episode(domain, vocab, ep, Replanner(domain, gen), ABLATIONS["full"])
                  for ep in tqdm(subset, desc=f"llm replanner constrained={constrained}", file=sys.stderr)]
        src = collections.Counter(d["source"] for t in traces for s in t.subtasks if (d := s.decision))
        used = f" (decisions: {', '.join(f'{s} {n}' for s, n in sorted(src.items()))})"
        name = f"full, {label} replanner" + (" + constrained decoding" if constrained else "")
        lines.append(_row(name, traces, time.perf_counter() - t1, used))
        decisions[name] = [{"episode": t.episode, "success": t.success, "decisions": [s.decision for s in t.subtasks
                                                                                    if s.decision]} for t in traces]
        print(lines[-1], file=sys.stderr)
    planner = Planner(domain, backend, strategy="zero_shot", constrained=True)
    t1 = time.perf_counter()
    traces, valid, lengths = [], 0, []
    for ep in tqdm(subset, desc="replaced planner", file=sys.stderr):
        env = AlfredWorld.from_floor_plan(ep.floor_plan, ep.seed).env_objects(domain)
        res = planner.plan(ep.instruction, env)
        valid += res.valid
        lengths.append(len(res.plan))
        traces.append(run_episode(domain, vocab, replace(ep, plan=tuple(res.plan)), Replanner(domain),
                                  ABLATIONS["full"]))
    note = f" (plans verified: {valid}/{len(subset)}, mean length {statistics.mean(lengths):.1f})"
    lines.append(_row(f"replaced planner ({label} zero-shot, constrained), rule replanner", traces,
                      time.perf_counter() - t1, note))
    return lines, decisions


if __name__ == "__main__":
    sys.exit(main())
