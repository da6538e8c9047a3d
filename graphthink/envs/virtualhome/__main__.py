"""`python -m graphthink.envs.virtualhome`: the VirtualHome task set, GT checks and planner evaluation.

    python -m graphthink.envs.virtualhome tasks --out data/virtualhome      # train.jsonl / test.jsonl
    python -m graphthink.envs.virtualhome gt --out out/vh_gt                 # GT programs and GT plans
    python -m graphthink.envs.virtualhome eval --domain domains/virtualhome.gt --n 26 --out out/vh
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path


def _write_jsonl(path: Path, rows: list[dict]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        for r in rows:
            f.write(json.dumps(r) + "\n")
    os.replace(tmp, path)


def cmd_tasks(args: argparse.Namespace) -> int:
    from graphthink.datasets.virtualhome import load_tasks, split

    train, test = split(load_tasks(), args.test_fraction, args.seed)
    for name, part in (("train", train), ("test", test)):
        _write_jsonl(Path(args.out) / f"{name}.jsonl", [json.loads(t.model_dump_json()) for t in part])
        print(f"wrote {args.out}/{name}.jsonl ({len(part)} tasks)")
    return 0


def cmd_gt(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from graphthink.datasets.virtualhome import load_tasks
    from graphthink.domain import load_domain
    from graphthink.envs.virtualhome.evaluate import evaluate, gt_plans, run_program, summarize, write_report

    tasks = load_tasks()
    t0 = time.perf_counter()
    programs = [run_program(t) for t in tqdm(tasks, desc="virtualhome GT programs", unit="task")]
    t1 = time.perf_counter()
    plans = evaluate(load_domain(args.domain), tasks, gt_plans, name="GT plans")
    t2 = time.perf_counter()
    results = {"gt_program": programs, "gt_plan": plans}
    write_report(Path(args.out), results)
    for name, js in results.items():
        s = summarize(js)
        print(f"{name}: {s['success']}% of {s['tasks']} satisfy their goals, {s['executable']}% executable")
        for j in js:
            if not j.success:
                print(f"  {j.task} ({j.family}): {j.error or 'goal not reached'}: {j.message[:160]} "
                      f"unmet={list(j.unmet)}")
    print(f"seconds: programs {t1 - t0:.1f}, plans {t2 - t1:.1f}; report in {args.out}/")
    return 0


def cmd_eval(args: argparse.Namespace) -> int:
    from graphthink.datasets.virtualhome import load_tasks, split, subsample
    from graphthink.domain import load_domain
    from graphthink.envs.virtualhome.evaluate import evaluate, planner_view, summarize, write_report
    from graphthink.planner import Planner, make_backend
    from graphthink.planner.prompting import Example

    train, test = split(load_tasks(), args.test_fraction, args.seed)
    tasks = subsample(test, args.n, args.seed) if args.n else test
    backend = make_backend(args.backend, args.model)
    results = {}
    for path in args.domain:
        domain = load_domain(path)
        examples = None
        if args.strategy in ("rag", "few_shot"):
            examples = []
            for t in train:
                env, _ = planner_view(domain, t)
                examples.append(Example(t.instruction, t.gt_plan, env))
        planner = Planner(domain, backend, strategy=args.strategy, constrained=args.constrained,
                          verify=not args.no_verify, max_iterations=args.max_iterations,
                          max_new_tokens=args.max_new_tokens, examples=examples, k=args.k)

        def plan_fn(task, planner=planner, domain=domain):
            env, initial = planner_view(domain, task)
            try:
                res = planner.plan(task.instruction, env, extra_state=initial)
            except ValueError as err:  # no subtask of the domain can take the task's objects
                return [], f"unsupported: {err}"
            return res.plan, ("" if res.plan else "parsing: the planner's output has no parsable steps")

        results[Path(path).stem] = evaluate(domain, tasks, plan_fn, name=Path(path).stem)
    write_report(Path(args.out), results)
    for name, js in results.items():
        s = summarize(js)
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
        if name == "gt":
            q.add_argument("--domain", default="domains/virtualhome.gt")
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
    try:
        return args.run(args)
    except (OSError, ValueError, RuntimeError) as err:
        print(f"virtualhome {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
