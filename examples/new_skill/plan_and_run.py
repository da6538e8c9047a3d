"""Plan with the new Dress skill and execute the plan in VirtualHome's simulator, on the shipped programs that
put on a headset: 415_1 (train split) and 59_1 (test split).

    python examples/new_skill/plan_and_run.py                                  # the untrained base
    bash examples/new_skill/train.sh                                          # teach the trained planner Dress
    python examples/new_skill/plan_and_run.py --model runs/new_skill/sft/adapter

The base plans with the task-graph prompt (which lists Dress) and graph-constrained decoding; an adapter with
the prompt it was trained on and state-aware decoding. Exit 0 when every plan uses Dress and reaches its goal.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from graphthink.datasets.virtualhome import load_tasks
from graphthink.domain import load_domain
from graphthink.envs.virtualhome.evaluate import planner_view
from graphthink.eval.judge import judge
from graphthink.models import default_strategy
from graphthink.plan import Step
from graphthink.planner import Planner, make_backend

HERE = Path(__file__).resolve().parent
PROGRAMS = ("415_1", "59_1")
INSTRUCTION = "Put on the headset."


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--model", default="base", help="an adapter directory (default: the untrained base)")
    args = ap.parse_args(argv)
    if args.model != "base" and not (Path(args.model) / "adapter_config.json").is_file():
        print(f"plan_and_run.py: error: {args.model}/adapter_config.json not found; build the adapter with "
              "`bash examples/new_skill/train.sh`", file=sys.stderr)
        return 2
    domain = load_domain(HERE / "virtualhome_dress.gt")
    adapter = args.model != "base"
    planner = Planner(domain, make_backend("transformers", args.model), strategy=default_strategy(args.model),
                      constrained=True, state_aware=adapter, verify=True, max_iterations=3, max_new_tokens=96)
    tasks = {t.id: t for t in load_tasks(["Listen to music"])}
    passed = True
    for pid in PROGRAMS:
        task = tasks[pid]
        env, initial = planner_view(domain, task)
        result = planner.plan(INSTRUCTION, env, extra_state=initial)
        print(f"{pid}: {INSTRUCTION!r} -> plan ({result.iterations} generation(s), verified: {result.valid}):")
        for step in result.plan:
            print(f"  {step.text()}")
        reached = report(domain, task, result.plan)
        passed &= reached and any(s.action == "Dress" for s in result.plan)
    # The task type's critical subtasks (get_dressed: PickUp(c), Dress(c)) as a plan, for comparison.
    critical = [Step(c.subtask, tuple("headset" if a.kind == "param" else a.value for a in c.args))
                for c in domain.task_by_name["get_dressed"].critical]
    print(f"critical subtasks of get_dressed: {', '.join(s.text() for s in critical)}")
    report(domain, tasks[PROGRAMS[0]], critical)
    return 0 if passed else 1


def report(domain, task, steps) -> bool:
    j = judge(domain, task, steps)
    print("  VirtualHome script: " + ("; ".join(j.script) or "(none)"))
    print(f"  goal {task.goal['goal']}: {'satisfied' if j.success else 'NOT satisfied'}"
          + (f" ({j.error}: {j.message})" if j.error else (f"; unmet {list(j.unmet)}" if j.unmet else "")))
    return j.success


if __name__ == "__main__":
    sys.exit(main())
