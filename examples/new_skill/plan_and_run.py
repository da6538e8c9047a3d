"""Plan with the new Dress skill (bundled SmolLM2, task graph, constrained decoding, verification) and execute
the plan in VirtualHome's simulator, on the shipped program 415_1 ("find headset and put it on your head").

    python examples/new_skill/plan_and_run.py
"""

from __future__ import annotations

import sys
from pathlib import Path

from graphthink.datasets.virtualhome import load_tasks
from graphthink.domain import load_domain
from graphthink.envs.virtualhome.evaluate import planner_view
from graphthink.eval.judge import judge
from graphthink.plan import Step
from graphthink.planner import Planner, make_backend

HERE = Path(__file__).resolve().parent


def main() -> int:
    domain = load_domain(HERE / "virtualhome_dress.gt")
    task = next(t for t in load_tasks(["Listen to music"]) if t.id == "415_1")
    env, initial = planner_view(domain, task)
    instruction = "Put on the headset."
    print(f"instruction: {instruction}\nobjects: {env}")
    planner = Planner(domain, make_backend("transformers", None), strategy="task_graph", constrained=True,
                      verify=True, max_iterations=3, max_new_tokens=96)
    result = planner.plan(instruction, env, extra_state=initial)
    print(f"plan ({result.iterations} generation(s), verified: {result.valid}):")
    for step in result.plan:
        print(f"  {step.text()}")
    planned = report(domain, task, result.plan)
    # The task type's critical subtasks (get_dressed: PickUp(c), Dress(c)) as a plan, for comparison.
    critical = [Step(c.subtask, tuple("headset" if a.kind == "param" else a.value for a in c.args))
                for c in domain.task_by_name["get_dressed"].critical]
    print(f"critical subtasks of get_dressed: {', '.join(s.text() for s in critical)}")
    report(domain, task, critical)
    return 0 if planned else 1


def report(domain, task, steps) -> bool:
    j = judge(domain, task, steps)
    print("  VirtualHome script: " + ("; ".join(j.script) or "(none)"))
    print(f"  goal {task.goal['goal']}: {'satisfied' if j.success else 'NOT satisfied'}"
          + (f" ({j.error}: {j.message})" if j.error else (f"; unmet {list(j.unmet)}" if j.unmet else "")))
    return j.success


if __name__ == "__main__":
    sys.exit(main())
