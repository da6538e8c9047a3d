"""`python -m graphthink.envs.virtualhome`: the VirtualHome task set, GT checks and planner evaluation.

    python -m graphthink.envs.virtualhome tasks --out data/virtualhome      # train.jsonl / test.jsonl
    python -m graphthink.envs.virtualhome gt --out out/vh_gt                 # GT programs and GT plans (both domains)
    python -m graphthink.envs.virtualhome eval --domain domains/virtualhome.gt --n 26 --out out/vh
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path


def _write_jsonl(path: Path, rows: list[dict]) -> None:
    from compiler.atomic import write_file

    write_file(path, "".join(json.dumps(r) + "\n" for r in rows))


def cmd_tasks(args: argparse.Namespace) -> int:
    """Rows carry the task, its GT plan and `env_objects`/`initial`/`goal_atoms` in `--domain`'s names, so the
    planner's load_examples and the trainers can read them."""
    from graphthink.datasets.virtualhome import load_tasks, split
    from graphthink.domain import load_domain
    from graphthink.envs.virtualhome.scene import scene_objects, scene_view

    domain = load_domain(args.domain)
    train, test = split(load_tasks(), args.test_fraction, args.seed)
    for name, part in (("train", train), ("test", test)):
        rows = []
        for t in part:
            graph = t.init_graph()
            view = scene_view(domain, graph, scene_objects(graph, t.instruction))  # what the planner is shown
            goal = scene_view(domain, graph, t.object_ids(), t.goal_spec()).goal
            rows.append({**json.loads(t.model_dump_json()), "domain": args.domain, "env_objects": view.env_objects,
                         "initial": [list(a) for a in view.initial], "goal_atoms": [g.to_json() for g in goal]})
        _write_jsonl(Path(args.out) / f"{name}.jsonl", rows)
        print(f"wrote {args.out}/{name}.jsonl ({len(part)} tasks)")
    return 0


def cmd_gt(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from graphthink.datasets.virtualhome import load_tasks, split
    from graphthink.domain import load_domain
    from graphthink.envs.virtualhome.evaluate import run_program
    from graphthink.envs.virtualhome.transfer import to_cross_domain
    from graphthink.eval.report import virtualhome_summary, write_virtualhome_report
    from graphthink.eval.virtualhome import evaluate, gt_plans

    tasks = load_tasks()
    if args.split != "all":
        tasks = split(tasks, args.test_fraction, args.seed)[args.split == "test"]
    cross = load_domain(args.cross_domain)

    def transferred(task):
        steps, _ = to_cross_domain(cross, task.plan_steps())
        return steps, "" if steps else "unsupported: no step of the GT plan has a cross-domain counterpart"

    t0 = time.perf_counter()
    programs = [run_program(t) for t in tqdm(tasks, desc="virtualhome GT programs", unit="task")]
    t1 = time.perf_counter()
    results = {"gt_program": programs,
               "gt_plan": evaluate(load_domain(args.domain), tasks, gt_plans, name="GT plans"),
               "gt_plan_cross_domain": evaluate(cross, tasks, transferred, name="GT plans, cross-domain")}
    t2 = time.perf_counter()
    write_virtualhome_report(Path(args.out), results)
    for name, js in results.items():
        s = virtualhome_summary(js)
        print(f"{name}: {s['success']}% of {s['tasks']} satisfy their goals, {s['executable']}% executable")
        for j in js:
            if not j.success and name != "gt_plan_cross_domain":
                print(f"  {j.id} ({j.task_type}): {j.error or 'goal not reached'}: {j.message[:160]} "
                      f"unmet={list(j.unmet)}")
    print(f"seconds: programs {t1 - t0:.1f}, plans {t2 - t1:.1f}; report in {args.out}/")
    return 0


def cmd_eval(args: argparse.Namespace) -> int:
    """As `graphthink eval --env virtualhome --planner llm`, for several domain variants side by side."""
    from graphthink.domain import load_domain
    from graphthink.eval.report import virtualhome_summary, write_virtualhome_report
    from graphthink.eval.virtualhome import evaluate, llm_plan_fn, vh_tasks
    from graphthink.planner import make_backend

    train, tasks = vh_tasks(args.n or None, args.seed, args.test_fraction)
    domains = {path: load_domain(path) for path in args.domain}  # bad domains fail before the model loads
    backend = make_backend(args.backend, args.model)
    results = {}
    for path, domain in domains.items():
        plan_fn = llm_plan_fn(domain, train, backend, args.strategy, args.constrained, not args.no_verify, k=args.k,
                              max_iterations=args.max_iterations, max_new_tokens=args.max_new_tokens)
        results[Path(path).stem] = evaluate(domain, tasks, plan_fn, name=Path(path).stem)
    write_virtualhome_report(Path(args.out), results)
    for name, js in results.items():
        s = virtualhome_summary(js)
        print(f"{name}: success {s['success']}%, executable {s['executable']}% on {s['tasks']} tasks; "
              f"errors {s['errors']}")
    print(f"report in {args.out}/")
    return 0


def main(argv: list[str] | None = None) -> int:
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    p = argparse.ArgumentParser(prog="python -m graphthink.envs.virtualhome", description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    for name, fn, help_ in (("tasks", cmd_tasks, "write the task set as train/test JSONL"),
                            ("gt", cmd_gt, "run GT programs and GT plans in the simulator"),
                            ("eval", cmd_eval, "plan the test split with the LLM planner and execute the plans")):
        q = sub.add_parser(name, help=help_)
        q.add_argument("--out", required=True)
        q.add_argument("--seed", type=int, default=0)
        q.add_argument("--test-fraction", type=float, default=0.3)
        q.set_defaults(run=fn)
        if name in ("gt", "tasks"):
            q.add_argument("--domain", default="domains/virtualhome.gt")
        if name == "gt":
            q.add_argument("--cross-domain", default="domains/alfred_virtualhome.gt")
            q.add_argument("--split", choices=("all", "train", "test"), default="all")
        if name == "eval":
            q.add_argument("--domain", action="append", required=True, help="a .gt domain (repeat for variants)")
            q.add_argument("--n", type=int, default=0, help="subsample of the test split (0: all)")
            q.add_argument("--strategy", default="task_graph")
            q.add_argument("--k", type=int, default=2, help="examples for rag/few_shot")
            q.add_argument("--constrained", action="store_true")
            q.add_argument("--no-verify", action="store_true")
            q.add_argument("--max-iterations", type=int, default=3)
            q.add_argument("--max-new-tokens", type=int, default=160)
            q.add_argument("--backend", default="transformers")
            q.add_argument("--model", default=None)
    args = p.parse_args(argv)
    from compiler import CompileError

    try:
        return args.run(args)
    except (OSError, ValueError, RuntimeError, CompileError) as err:
        lines = str(err).strip().splitlines() or [type(err).__name__]
        print(f"virtualhome {args.command}: error: {' '.join(x.strip() for x in lines[:2])}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
