"""`graphthink demo`: the main job on the embedded default, end to end in one command.

Compiles domains/alfred.gt, generates an ALFRED task in an unseen floor plan (valid_unseen), plans it with the
trained planner (SmolLM2-135M-Instruct + the shipped LoRA adapter; state-aware constrained decoding,
Verify -> Feedback -> Correct),
then runs the closed loop in the symbolic ALFRED world (memory-aware executor, scene-graph memory, event-driven
replanning with the model and the task-graph rule fallback) and prints the trace and the outcome.
"""

from __future__ import annotations

import argparse
from pathlib import Path

TASK_TYPES = ("pick_heat_then_place_in_recep", "pick_and_place_with_movable_recep", "pick_clean_then_place_in_recep",
              "pick_cool_then_place_in_recep", "pick_two_obj_and_place", "look_at_obj_in_light",
              "pick_and_place_simple")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="plan and run one ALFRED task with the bundled model, end to end",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task-type", default=TASK_TYPES[0], choices=TASK_TYPES)
    p.add_argument("--seed", type=int, default=0, help="task sampling seed (default 0)")
    p.add_argument("--unconstrained", action="store_true", help="decode without the task-graph grammar and the "
                   "state-aware step mask")
    p.add_argument("--model", default=None, help="the trained planner (default), 'base' for the untrained "
                   "SmolLM2-135M-Instruct, or a local HF model / LoRA adapter directory")
    p.add_argument("--trace", type=Path, help="also write the closed-loop trace JSON here")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from graphthink.commands.run import _write_json
    from graphthink.datasets import generate, spec_for
    from graphthink.domain import load_domain
    from graphthink.envs.alfred import AlfredWorld
    from graphthink.loop import ablation, run_episode
    from graphthink.memory.vocab import Vocabulary
    from graphthink.models import default_strategy, model_label
    from graphthink.planner import Planner, make_backend
    from graphthink.replanning.backends import ReplanGenerator
    from graphthink.replanning.episodes import from_row
    from graphthink.replanning.replanner import Replanner
    from graphthink.replanning.show import TracePrinter

    console = Console(highlight=False)
    domain = load_domain()
    console.print(f"[bold]domain[/] {domain.name}: {len(domain.subtasks)} subtasks, {len(domain.edges)} task-graph "
                  f"edges, {len(domain.tasks)} task types")
    rows = generate(spec_for("valid_unseen"), n=len(TASK_TYPES) * 3, seed=args.seed, progress=False)
    row = next((r for r in rows if r.task_type == args.task_type), None)
    if row is None:
        console.print(f"graphthink demo: error: no feasible {args.task_type} task for seed {args.seed}", style="red")
        return 1
    env = AlfredWorld.from_floor_plan(row.floor_plan, row.seed).env_objects(domain)
    console.print(f"[bold]task[/] {row.id} in {row.floor_plan} (unseen scene): {row.instruction}")
    console.print("[bold]objects[/] " + "; ".join(f"{c}: {len(v)}" for c, v in env.items()))
    backend = make_backend(model=args.model)
    strategy = default_strategy(args.model)
    console.print(f"[bold]planner[/] {model_label(args.model)}, {strategy} prompt, "
                  f"{'unconstrained' if args.unconstrained else 'state-aware constrained'} decoding")
    planner = Planner(domain, backend, strategy=strategy, constrained=not args.unconstrained,
                      state_aware=not args.unconstrained)
    result = planner.plan(row.instruction, env)
    console.print(f"[bold]plan[/] ({result.seconds:.1f} s, {result.iterations} verification round(s), "
                  f"{'valid' if result.valid else 'INVALID'}):")
    for i, step in enumerate(result.plan, 1):
        console.print(f"  {i:>2}. {step.text()}")
    for err in result.errors:
        console.print(f"  [yellow]verifier:[/] {err.feedback()}")
    console.print("[bold]ground truth[/] " + ", ".join(row.gt_plan))
    replanner = Replanner(domain, ReplanGenerator(backend, constrained=not args.unconstrained))
    episode = from_row(row, plan=tuple(result.plan))
    printer = TracePrinter(console)
    printer.header(episode, "full", "llm")
    trace = run_episode(domain, Vocabulary(domain), episode, replanner, ablation("full"), on_subtask=printer.subtask)
    printer.outcome(trace)
    if args.trace is not None:
        _write_json(args.trace, trace.to_json())
    return 0 if trace.success else 1
