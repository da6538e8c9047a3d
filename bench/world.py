"""Benchmark of the ALFRED world and executor, with unified-planning's plan validator on the same traces.

    python bench/world.py [--long data/generated/long.jsonl] [--per-type 100] [--validate-long 10]
                          [--out bench/results/world.md]

1. ALFRED's 7 task types: `--per-type` tasks each (graphthink.envs.alfred.sampling: feasible arguments and
   hand-written oracle plans, 30% with a sliced object), executed with memory and without (the paper's
   ablation); every memory trace is translated to alfred.pddl and validated (world and PDDL must agree).
2. The long-horizon set (1,396 tasks, graphthink.datasets; generated into `--long` if the file is missing):
   the time to evaluate it with the oracle planner (GT plans): world creation + execution + instance-level
   goal check, and the validator's time on `--validate-long` traces per task type of the same run (projected
   to the whole set for the ratio).
3. Low-level steps per second: the world alone (replaying the long set's recorded actions) and with the
   executor's policy. The script pins itself to one core.
"""

from __future__ import annotations

import argparse
import os
import platform
import random
import sys
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tqdm import tqdm  # noqa: E402

from compiler.atomic import write_file  # noqa: E402
from graphthink.domain import load_domain  # noqa: E402
from graphthink.envs.alfred import AlfredWorld, floor_plans  # noqa: E402
from graphthink.envs.alfred.pddl import Validator, translate  # noqa: E402
from graphthink.envs.alfred.sampling import TASK_TYPES, sample_task  # noqa: E402
from graphthink.executor import Executor  # noqa: E402
from graphthink.plan import Step  # noqa: E402


def values(task, args):
    return {p.name: args.get(p.name, p.default or "") for p in task.params}


NOTES = ("Notes: a dropped PickupObject in look_at_obj_in_light leaves no precondition unmet (the lamp still "
         "switches on), so the world reports goal_unmet for it. pick_two without memory fails by re-picking the "
         "object it just placed, right where it stands, hence its fewer actions and nav steps. The long set's "
         "generator keeps a row only if its GT plan succeeds in this world, so its SR is 100% by construction; "
         "the independent evidence is the sampled ALFRED tasks and the PDDL agreement.")
EXPECTED = {"drop": "missing_step", "swap": "wrong_order", "wrong_object": "affordance"}


def corrupt(plan: tuple[Step, ...], kind: str, w: AlfredWorld) -> list[Step] | None:
    """drop: the first PickupObject removed; swap: it and the step after it exchanged; wrong_object: the last
    step's target replaced by a type of the scene that cannot serve (cannot hold the object / be switched on)."""
    steps = list(plan)
    first = next(i for i, s in enumerate(steps) if s.action == "PickupObject")
    if kind == "drop":
        return steps[:first] + steps[first + 1:]
    if kind == "swap":
        if steps[first + 1].action in ("ToggleObject",):
            return None  # independent steps: swapping them is not an error
        steps[first], steps[first + 1] = steps[first + 1], steps[first]
        return steps
    last = steps[-1]
    recs = sorted({w.type_of(r) for r in w.receptacles})
    if last.action == "PutObject":
        bad = [r for r in recs if not w.cls.can_contain(r, last.args[0])]
        return [*steps[:-1], Step("PutObject", (last.args[0], bad[0]))] if bad else None
    return [*steps[:-1], Step(last.action, (recs[0],))]


def alfred_section(per_type: int, validator: Validator) -> tuple[list[str], dict]:
    domain = load_domain()
    plans = floor_plans()
    rows = []
    agg: dict[str, dict] = {}
    for tt in TASK_TYPES:
        task = domain.task_by_name[tt]
        s = defaultdict(float)
        k = 0
        bar = tqdm(total=per_type, desc=f"alfred {tt}", unit="task", leave=False)
        while s["n"] < per_type and k < per_type * 40:
            name = plans[k % len(plans)]
            seed = k // len(plans)
            k += 1
            w = AlfredWorld.from_floor_plan(name, seed)
            st = sample_task(w, tt, random.Random(f"bench|{name}|{seed}|{tt}"))
            if st is None:
                continue
            init = w.copy()
            res = Executor(w, domain).run_plan(st.plan, task, st.args)
            ablate = Executor(init.copy(), domain, memory=False).run_plan(st.plan, task, st.args)
            pt = translate(init, [t.feedback for t in res.low_level_trace], task.goal, values(task, st.args))
            t0 = time.perf_counter()
            ok, _ = validator.validate(pt)
            s["val_s"] += time.perf_counter() - t0
            s["n"] += 1
            s["sliced"] += any(x.action == "SliceObject" for x in st.plan)
            s["sr"] += res.success
            s["pddl"] += ok
            s["agree"] += ok == res.success
            s["sr_nomem"] += ablate.success
            s["acts"] += res.n_actions
            s["acts_nomem"] += ablate.n_actions
            s["nav"] += res.nav_cost
            s["nav_nomem"] += ablate.nav_cost
            for kind in EXPECTED:
                bad = corrupt(st.plan, kind, init)
                if bad is None:
                    continue
                cr = Executor(init.copy(), domain).run_plan(bad, task, st.args)
                s[f"{kind}_n"] += 1
                s[f"{kind}_failed"] += not cr.success
                s[f"{kind}_right"] += cr.failure == EXPECTED[kind]
                s[f"{kind}:{cr.failure or 'success'}"] += 1
            bar.update(1)
        bar.close()
        n = s["n"] or 1
        agg[tt] = s
        rows.append(f"| {tt} | {int(s['n'])} ({int(s['sliced'])} sliced) | {s['sr'] / n:.1%} | {s['pddl'] / n:.1%} "
                    f"| {int(s['agree'])}/{int(s['n'])} | {s['sr_nomem'] / n:.1%} | {s['acts'] / n:.1f} / "
                    f"{s['acts_nomem'] / n:.1f} | {s['nav'] / n:.1f} / {s['nav_nomem'] / n:.1f} "
                    f"| {1000 * s['val_s'] / n:.0f} |")
    return rows, agg


def ensure_long(path: Path) -> float:
    if path.exists():
        return 0.0
    from graphthink.datasets import generate, spec_for, write_rows

    t0 = time.perf_counter()
    write_rows(path, generate(spec_for("long"), 1396, 0))
    return time.perf_counter() - t0


def long_section(path: Path, per_type_validate: int, validator: Validator) -> dict:
    from graphthink.datasets import read_rows

    rows = read_rows(path)
    domains = {d: load_domain(ROOT / d) for d in {r.domain for r in rows}}
    plans = [(r, domains[r.domain].task_by_name[r.task_type], [Step.parse(s) for s in r.gt_plan]) for r in rows]
    t0 = time.perf_counter()
    results = []
    for r, task, steps in plans:  # the measured loop: world creation + execution + goal check
        w = AlfredWorld.from_floor_plan(r.floor_plan, r.seed)
        res = Executor(w, domains[r.domain]).run_plan(steps, task, r.task_args)  # type: ignore[arg-type]
        results.append(res)
    world_s = time.perf_counter() - t0
    n_actions = sum(res.n_actions for res in results)
    # the world alone: replay the recorded low-level actions on fresh worlds
    t0 = time.perf_counter()
    for (r, _, _), res in zip(plans, results, strict=True):
        w = AlfredWorld.from_floor_plan(r.floor_plan, r.seed)
        for t in res.low_level_trace:
            w.step(t.action)
    replay_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    for r, _, _ in plans:
        AlfredWorld.from_floor_plan(r.floor_plan, r.seed)
    create_s = time.perf_counter() - t0
    # the validator on a sample of the same traces
    by_type: dict[str, list[int]] = defaultdict(list)
    for i, (r, _, _) in enumerate(plans):
        if len(by_type[r.task_type]) < per_type_validate:
            by_type[r.task_type].append(i)
    sample = [i for idx in by_type.values() for i in idx]
    val_s, agree, translate_s = 0.0, 0, 0.0
    for i in tqdm(sample, desc="validator (long)", unit="task", leave=False):
        r, task, _ = plans[i]
        t1 = time.perf_counter()
        init = AlfredWorld.from_floor_plan(r.floor_plan, r.seed)
        pt = translate(init, [t.feedback for t in results[i].low_level_trace], task.goal, values(task, r.task_args))
        t2 = time.perf_counter()
        ok, _ = validator.validate(pt)
        val_s += time.perf_counter() - t2
        translate_s += t2 - t1
        agree += ok == results[i].success
    per_world = world_s / len(plans)
    per_val = val_s / max(len(sample), 1)
    horizons = defaultdict(list)
    for (r, _, _), res in zip(plans, results, strict=True):
        horizons[r.horizon].append(res)
    return {"n": len(plans), "types": len({r.task_type for r in rows}), "world_s": world_s,
            "sr": sum(x.success for x in results) / len(plans),
            "gc": sum(x.goal.gc for x in results if x.goal) / len(plans), "actions": n_actions,
            "replay_s": replay_s, "create_s": create_s, "per_world_ms": 1000 * per_world,
            "val_n": len(sample), "val_s": val_s, "per_val_ms": 1000 * per_val, "agree": agree,
            "translate_ms": 1000 * translate_s / max(len(sample), 1),
            "projected_val_s": per_val * len(plans), "ratio": per_val / per_world,
            "horizons": {h: (len(v), sum(x.success for x in v) / len(v), sum(x.n_actions for x in v) / len(v))
                         for h, v in sorted(horizons.items())}}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--long", type=Path, default=ROOT / "data" / "generated" / "long.jsonl")
    ap.add_argument("--per-type", type=int, default=100)
    ap.add_argument("--validate-long", type=int, default=10)
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "world.md")
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    t0 = time.perf_counter()
    validator = Validator()
    setup_s = time.perf_counter() - t0
    gen_s = ensure_long(args.long)
    alfred_rows, agg = alfred_section(args.per_type, validator)
    lg = long_section(args.long, args.validate_long, validator)
    cmd = " ".join(["python bench/world.py", *sys.argv[1:]])
    corr_rows = []
    for kind, want in EXPECTED.items():
        n = sum(a[f"{kind}_n"] for a in agg.values())
        failed = sum(a[f"{kind}_failed"] for a in agg.values())
        right = sum(a[f"{kind}_right"] for a in agg.values())
        cats: dict[str, float] = defaultdict(float)
        for a in agg.values():
            for key, v in a.items():
                if key.startswith(kind + ":"):
                    cats[key.split(":", 1)[1]] += v
        hist = ", ".join(f"{c} {int(v)}" for c, v in sorted(cats.items(), key=lambda kv: -kv[1]))
        corr_rows.append(f"| {kind} | {int(n)} | {failed / max(n, 1):.1%} | {want} | {right / max(n, 1):.1%} "
                         f"| {hist} |")
    total_alfred = sum(s["n"] for s in agg.values())
    lines = [
        "# World and executor benchmark", "",
        f"Command: `{cmd}`  ",
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores shared, pinned to 1 core; "
        f"Python {platform.python_version()}; unified-planning sequential_plan_validator. All numbers from one run.",
        "",
        f"## Long-horizon set ({lg['n']} tasks, {lg['types']} types, 7-12 subtasks), oracle planner (GT plans)", "",
        "| measure | value |", "|---|---|",
        f"| evaluate the whole set (world creation + execution + goal check) | **{lg['world_s']:.2f} s** "
        f"(target < 60 s) |",
        f"| per task | {lg['per_world_ms']:.2f} ms |",
        f"| SR / GC | {lg['sr']:.1%} / {lg['gc']:.1%} |",
        f"| low-level actions | {lg['actions']} |",
        f"| low-level steps/s, executor (policy + world) | {lg['actions'] / lg['world_s']:,.0f} |",
        f"| low-level steps/s, world alone (replay) | "
        f"{lg['actions'] / max(lg['replay_s'] - lg['create_s'], 1e-9):,.0f} |",
        f"| world creation | {1000 * lg['create_s'] / lg['n']:.3f} ms per world |",
        f"| unified-planning validator, same traces | {lg['per_val_ms']:.0f} ms per task on {lg['val_n']} traces "
        f"({args.validate_long} per type), + {lg['translate_ms']:.1f} ms translation; world and PDDL agree on "
        f"{lg['agree']}/{lg['val_n']} |",
        f"| validator projected to the whole set | {lg['projected_val_s']:.0f} s |",
        f"| **ratio validator / world, per task** | **{lg['ratio']:.0f}x** |",
        "",
        "Per horizon (subtasks): n, SR, mean low-level actions: " + "; ".join(
            f"{h}: {n}, {sr:.0%}, {a:.0f}" for h, (n, sr, a) in lg["horizons"].items()),
        "",
        f"## ALFRED's 7 task types ({int(total_alfred)} tasks), oracle plans, every trace validated", "",
        "| task type | n | SR world | valid PDDL | agree | SR w/o memory | actions mem / w/o | nav steps mem / w/o "
        "| validator ms/task |",
        "|---|---|---|---|---|---|---|---|---|",
        *alfred_rows, "",
        "Corrupted oracle plans (same tasks): drop = the first PickupObject removed, swap = it and the next step "
        "exchanged (skipped where they are independent), wrong_object = the last step's target replaced by a "
        "scene type that cannot serve. Category from `ExecutionResult.failure`.", "",
        "| corruption | n | failed | expected category | with that category | categories |",
        "|---|---|---|---|---|---|",
        *corr_rows, "",
        "w/o memory: `Executor(memory=False)`, the paper's ablation (no cached sightings, no instance records: the "
        "second PickupObject of pick_two may take the object already placed). Validator setup (parsing "
        f"alfred_fixed.pddl once): {setup_s:.2f} s."
        + (f" Generating the long set took {gen_s:.0f} s (not part of the measurement)." if gen_s else ""),
        "", NOTES, "",
    ]
    write_file(args.out, "\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
