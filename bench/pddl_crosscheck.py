"""Cross-check in the other direction: ALFRED's planner's plans must be plans the domain accepts.

    python bench/pddl_crosscheck.py [--n 840] [--out bench/results/pddl_crosscheck.md]

For each of ALFRED's 7 task types over the 120 floor plans (one task per floor plan and type; further
placements when fewer than `--n` remain), the task's arguments are drawn as the dataset generator draws them
(graphthink.datasets.tasks.sample_args), tasks whose goal already holds are skipped, and the problem (the
scene's relevant objects, the goal over its instances) is solved by Fast Downward through unified-planning on
domains/data/alfred_fixed.pddl. The plan is abstracted into alfred.gt subtasks (graphthink.envs.alfred.planning)
and checked three ways: the task graph (start node, every transition an edge), the type-level semantics (the
verifier's node, edge and state checks, then the goal), and the ALFRED world (the executor runs it).
"""

from __future__ import annotations

import argparse
import random
import sys
import time
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from graphthink.datasets.generators import ALFRED, ALFRED_TYPES  # noqa: E402
from graphthink.datasets.scene import scene  # noqa: E402
from graphthink.datasets.tasks import sample_args  # noqa: E402
from graphthink.datasets.world_check import run_in_semantics, run_in_world  # noqa: E402
from graphthink.domain import load_domain  # noqa: E402
from graphthink.envs.alfred import AlfredWorld, floor_plans  # noqa: E402
from graphthink.envs.alfred.planning import Solver, abstract, problem  # noqa: E402
from graphthink.planner.verify import verify_steps  # noqa: E402
from graphthink.search import graph_valid  # noqa: E402
from graphthink.simulate import GoalAtom, ground_goal  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=840, help="tasks to check (default: 7 types x 120 floor plans)")
    ap.add_argument("--out", default=str(ROOT / "bench" / "results" / "pddl_crosscheck.md"))
    args = ap.parse_args()
    domain_path = str(ROOT / ALFRED)
    domain = load_domain(domain_path)
    t0 = time.perf_counter()
    solver = Solver()
    t_init = time.perf_counter() - t0
    counts: Counter[str] = Counter()
    per_type: dict[str, Counter[str]] = {t: Counter() for t in ALFRED_TYPES}
    exceptions: list[str] = []
    t_plan = t_check = 0.0
    placement = 0
    while counts["tasks"] < args.n and placement < 5:
        for fp in floor_plans():
            for task_type in ALFRED_TYPES:
                if counts["tasks"] >= args.n:
                    break
                sc = scene(domain_path, fp)
                task = domain.task_by_name[task_type]
                world = AlfredWorld.from_floor_plan(fp, placement)
                values = sample_args(task, sc, world.counts(), random.Random(f"{fp}|{task_type}|{placement}"))
                if values is None:
                    counts["skipped: no objects for the type"] += 1
                    continue
                if world.check_goal(task, values).success:
                    counts["skipped: goal holds initially"] += 1
                    continue
                counts["tasks"] += 1
                per_type[task_type]["tasks"] += 1
                what = f"{fp} seed {placement} {task_type}{values}"
                t1 = time.perf_counter()
                plan = solver.solve(problem(world, task.goal, values, name=f"{fp}_{task_type}"))
                t2 = time.perf_counter()
                t_plan += t2 - t1
                if plan is None:
                    exceptions.append(f"{what}: Fast Downward found no plan")
                    continue
                counts["solved"] += 1
                steps = abstract(plan)
                env, placed = sc.env_objects, placements(world, ground_goal(task.goal, values))
                graph = bool(steps) and steps[0].action in domain.start_subtasks and graph_valid(domain, steps)
                v = verify_steps(domain, steps, env, placed)
                sem = v.valid and run_in_semantics(domain, env, steps, ground_goal(task.goal, values), placed).success
                world_ok = run_in_world(domain, fp, placement, steps, task, values)
                t_check += time.perf_counter() - t2
                ok = {"graph": graph, "semantics": sem, "world": world_ok.success}
                for k, good in ok.items():
                    counts[k] += good
                    per_type[task_type][k] += good
                accepted = graph and sem
                counts["accepted"] += accepted
                per_type[task_type]["accepted"] += accepted
                if not (accepted and world_ok.success):
                    why = "; ".join(e.message for e in v.errors) or world_ok.message
                    exceptions.append(f"{what}: {[s.text() for s in steps]} {ok} {why}")
                if counts["tasks"] % 50 == 0:  # a partial report survives an interrupted run
                    write(Path(args.out), counts, per_type, exceptions, t_init, t_plan, t_check,
                          time.perf_counter() - t0, args.n)
        placement += 1
    total = time.perf_counter() - t0
    write(Path(args.out), counts, per_type, exceptions, t_init, t_plan, t_check, total, args.n)
    print(Path(args.out).read_text(encoding="utf-8"))
    return 0


def placements(world: AlfredWorld, goal: Sequence[GoalAtom]) -> list[tuple[str, ...]]:
    """What the planner knew and the type-level state otherwise lacks: the scene's goal atoms that already hold
    (`in(Mug, CounterTop)`: a mug already on the counter needs no PutObject) and how many instances of each
    type there are."""
    out, seen, wanted = [], set(), {g.atom for g in goal}
    for o in world.objects.values():
        atom = ("in", o.type, world.type_of(o.parent)) if o.parent is not None and not o.gone else None
        if atom in wanted:
            out.append(atom)
        if o.type in seen:
            out.append(("exists", o.type))  # a second instance: the type-level state counts instances
        seen.add(o.type)
    return out


def pct(a: int, b: int) -> str:
    return f"{100 * a / b:.2f}" if b else "-"


def write(out: Path, c: Counter, per_type: dict, exceptions: list[str], t_init: float, t_plan: float,
          t_check: float, total: float, n: int) -> None:
    lines = ["# PDDL cross-check: ALFRED's planner's plans in the domain", "",
             "```", f"python bench/pddl_crosscheck.py --n {n}", "```", "",
             f"{c['tasks']} tasks (ALFRED's 7 types over the 120 floor plans), solved by Fast Downward (unified-"
             "planning `fast-downward`, lama-first) on alfred_fixed.pddl, abstracted into alfred.gt subtasks and "
             "checked: task graph (start node and edges), type-level semantics (verifier node/edge/state + goal), "
             "ALFRED world (executor).", "",
             "| type | tasks | solved | graph % | semantics % | accepted % | executed % |",
             "|---|---|---|---|---|---|---|"]
    for t, k in [*per_type.items(), ("all", c)]:
        lines.append(f"| {t} | {k['tasks']} | {k['solved'] if t == 'all' else k['tasks']} | "
                     f"{pct(k['graph'], k['tasks'])} | {pct(k['semantics'], k['tasks'])} | "
                     f"{pct(k['accepted'], k['tasks'])} | {pct(k['world'], k['tasks'])} |")
    skipped = ", ".join(f"{k[len('skipped: '):]}: {v}" for k, v in sorted(c.items()) if k.startswith("skipped"))
    lines += ["", f"Skipped candidates: {skipped or 'none'}.", "",
              f"Time: {total:.1f} s in all ({t_init:.1f} s parsing the domain and starting the engine, "
              f"{t_plan:.1f} s building problems and planning, {t_check:.1f} s checking); "
              f"{t_plan / max(c['tasks'], 1):.2f} s a task to plan.", "",
              f"Exceptions ({len(exceptions)}):" if exceptions else "Exceptions: none.", ""]
    lines += [f"- {e}" for e in exceptions]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")


if __name__ == "__main__":
    sys.exit(main())
