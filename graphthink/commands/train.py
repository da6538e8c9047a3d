"""`graphthink train`: GRPO with the task-graph rewards on TRL (see docs/training.md)."""

from __future__ import annotations

import argparse
import sys


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("train", help="GRPO-train the planner with the task-graph rewards (TRL)",
                              description="GRPO-train the planner with the task-graph rewards (TRL GRPOTrainer).")
    p.add_argument("--domain", default=None, help="a .gt file, build dir or IR JSON (default: domains/alfred.gt)")
    p.add_argument("--dataset", required=True, help="training rows (JSONL: instruction, env_objects, gt_plan, ...)")
    p.add_argument("--config", required=True, help="training config (YAML or JSON), e.g. configs/cpu_smoke.yaml")
    p.add_argument("--output", required=True, help="output directory (checkpoints, metrics, plot, model/)")
    p.add_argument("--resume", action="store_true", help="continue from the latest checkpoint in --output")
    p.add_argument("--ablation", default=None, help="override the config's ablation row (see docs/training.md)")
    p.add_argument("--max-steps", type=int, default=None, help="override grpo.max_steps")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from graphthink.domain import load_domain
    from graphthink.rewards import ablation_settings
    from graphthink.training.config import load_config
    from graphthink.training.grpo import train

    config = load_config(args.config)
    if args.ablation is not None:
        ablation_settings(args.ablation)  # fail early on an unknown row
        config = config.model_copy(update={"ablation": args.ablation})
    if args.max_steps is not None:
        config = config.model_copy(update={"grpo": {**config.grpo, "max_steps": args.max_steps}})
    domain = load_domain(args.domain)
    result = train(domain, args.dataset, config, args.output, resume=args.resume)
    print(f"trained {result.steps} steps -> {result.model_dir} (metrics {result.metrics}"
          + (f", plot {result.plot})" if result.plot else ")"), file=sys.stderr)
    return 0
