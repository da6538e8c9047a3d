"""`graphthink run --env alfred --task ID | --instruction TEXT`: the closed loop in the world, with a trace.

Plan -> execute -> events -> replan: prints every subtask with its low-level actions, the executor's events,
the replanner's decisions (and who made them), the scene-graph changes and the outcome; `--trace` writes the
same as JSON (atomically).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

PLANNERS = ("given", "llm", "search")
REPLANNERS = ("rule", "llm")


def register(sub: argparse._SubParsersAction) -> None:
    from graphthink.ablations import ABLATIONS

    p = sub.add_parser("run", help="run the closed loop (plan, execute, replan) in a world and print the trace",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--domain", default=None, help="domain .gt / build dir / IR JSON (default domains/alfred.gt)")
    p.add_argument("--env", default="alfred", choices=("alfred",), help="the world (only the ALFRED world here)")
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--task", help="task id: a row of --dataset, else a task of the replanning benchmark set "
                                     "(graphthink.replanning.mismatch, e.g. hidden-FloorPlan3-0-...)")
    what.add_argument("--instruction", help="free instruction, planned by --planner llm; its goal is checked when "
                                            "it matches one of the domain's task templates")
    p.add_argument("--dataset", help="JSONL dataset (graphthink dataset ...) to look --task up in")
    p.add_argument("--floor-plan", default="FloorPlan1", help="floor plan for --instruction (default FloorPlan1)")
    p.add_argument("--seed", type=int, default=0, help="object placement seed for --instruction (default 0)")
    p.add_argument("--noise", default=None, metavar="MISS,WRONG",
                   help="perception noise: miss and wrong-relation probabilities, e.g. 0.5,0.3")
    p.add_argument("--ablation", default="full", choices=tuple(ABLATIONS),
                   help="full system or one of the paper's ablations (default full)")
    p.add_argument("--planner", default=None, choices=PLANNERS,
                   help="initial plan: given (the task's plan; default for --task), search (task-graph beam "
                        "search baseline), llm (default for --instruction)")
    p.add_argument("--strategy", default=None, help="LLM planner prompting strategy (default: the model's own)")
    p.add_argument("--replanner", default="rule", choices=REPLANNERS,
                   help="decision source: rule (task graph + scene graph) or llm (model, rule fallback)")
    p.add_argument("--model", default=None, help="the trained planner (default), 'base' for the untrained "
                   "SmolLM2-135M-Instruct, or a local HF model / LoRA adapter directory")
    p.add_argument("--constrained", action="store_true", help="graph-constrained decoding for the LLM")
    p.add_argument("--state-aware", action="store_true",
                   help="state-aware constrained decoding: only subtasks whose preconditions hold (implies "
                        "--constrained)")
    p.add_argument("--max-replans", type=int, default=6, help="revision budget (default 6)")
    p.add_argument("--max-subtasks", type=int, default=40, help="executed-subtask bound (default 40)")
    p.add_argument("--trace", type=Path, help="write the trace JSON here")
    p.add_argument("--quiet", action="store_true", help="print only the outcome line")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from rich.console import Console

    from graphthink.domain import load_domain
    from graphthink.loop import ablation, run_episode
    from graphthink.memory.vocab import Vocabulary
    from graphthink.replanning.episodes import episode_for
    from graphthink.replanning.replanner import Replanner
    from graphthink.replanning.show import TracePrinter

    console = Console(highlight=False)
    from graphthink.instructions import MAX_INSTRUCTION_CHARS

    if args.instruction is not None and not 1 <= len(args.instruction.strip()) <= MAX_INSTRUCTION_CHARS:
        console.print(f"graphthink run: error: --instruction must be 1 to {MAX_INSTRUCTION_CHARS:,} characters",
                      style="red")
        return 2
    if args.max_replans < 0 or args.max_subtasks < 1:
        console.print("graphthink run: error: --max-replans must be >= 0 and --max-subtasks >= 1", style="red")
        return 2
    domain = load_domain(args.domain)
    if "alfred" not in domain.translations:
        console.print(f"graphthink run: error: domain '{domain.name}' has no 'translate alfred' block, so the "
                      "ALFRED world cannot execute its subtasks (use a domain that translates to the alfred "
                      "target, e.g. domains/alfred.gt)", style="red", soft_wrap=True)
        return 2
    episode = episode_for(domain, args)
    cfg = replace(ablation(args.ablation), max_subtasks=args.max_subtasks)
    backend = None
    if args.replanner == "llm":
        from graphthink.planner.backends import make_backend
        from graphthink.replanning.backends import ReplanGenerator

        backend = ReplanGenerator(make_backend(model=args.model), constrained=args.constrained)
    replanner = Replanner(domain, backend, max_replans=args.max_replans)
    printer = TracePrinter(console, quiet=args.quiet)
    printer.header(episode, args.ablation, args.replanner)
    trace = run_episode(domain, Vocabulary(domain), episode, replanner, cfg, on_subtask=printer.subtask)
    printer.outcome(trace)
    if args.trace is not None:
        _write_json(args.trace, trace.to_json())
    return 0 if trace.success and trace.goal_checked else 1  # 0 only when a goal was checked and reached


def _write_json(path: Path, data: dict) -> None:
    from compiler.atomic import write_file

    write_file(path, json.dumps(data, indent=1))
