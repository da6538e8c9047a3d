"""`graphthink train`: SFT (TRL SFTTrainer) and GRPO with the task-graph rewards (TRL GRPOTrainer); see
docs/training.md. The config's `stage` picks one; GRPO continues an SFT adapter given as `init_adapter`."""

from __future__ import annotations

import argparse
import sys


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("train", help="train the planner: SFT on GT plans, GRPO with the task-graph rewards",
                              description="Train the planner: SFT (TRL SFTTrainer) or GRPO with the task-graph "
                                          "rewards (TRL GRPOTrainer), as the config's `stage` says.")
    p.add_argument("--domain", default=None,
                   help="a .gt file, build dir or IR JSON that prompts every row (default: each row's own `domain`, "
                        "domains/alfred.gt where absent; GRPO: the one domain the rows name)")
    p.add_argument("--dataset", required=True, action="append",
                   help="training rows (JSONL: instruction, env_objects, gt_plan, ...); repeat to join sets")
    p.add_argument("--config", required=True, help="training config (YAML or JSON), e.g. configs/cpu_smoke.yaml")
    p.add_argument("--output", required=True, help="output directory (checkpoints, metrics, plot, model/)")
    p.add_argument("--resume", action="store_true", help="continue from the latest checkpoint in --output")
    p.add_argument("--ablation", default=None, help="override the config's ablation row (see docs/training.md)")
    p.add_argument("--max-steps", type=int, default=None, help="override max_steps of the stage")
    p.add_argument("--stage", choices=("sft", "grpo"), default=None, help="override the config's stage")
    p.add_argument("--stop-after", type=int, default=None,
                   help="end after this step, keeping the learning-rate schedule of --max-steps")
    p.add_argument("--init-adapter", default=None, help="GRPO: start from this SFT adapter directory")
    p.add_argument("--inst-mode", default=None,
                   help="GRPO: override the config's R_inst mode (graphthink.rewards.INST_MODES: two_stage, "
                        "critical_only, gt_only, goal, goal_share)")
    p.add_argument("--sample-under", choices=("none", "graph", "state_aware"), default=None,
                   help="GRPO: draw the samples under the planner's decoding mask (override the config's "
                        "sample_under; see docs/training.md)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from graphthink.domain import load_domain
    from graphthink.rewards import ablation_settings
    from graphthink.training.config import load_config, with_override
    from graphthink.training.data import is_replan_row, load_rows
    from graphthink.training.grpo import train
    from graphthink.training.sft import train_sft

    config = load_config(args.config)
    if args.stage is not None:
        config = config.model_copy(update={"stage": args.stage})
    if args.init_adapter is not None:
        config = config.model_copy(update={"init_adapter": args.init_adapter})
    if args.stop_after is not None:
        config = config.model_copy(update={"stop_after": args.stop_after})
    if args.inst_mode is not None:
        from graphthink.rewards import INST_MODES

        if args.inst_mode not in INST_MODES:
            raise ValueError(f"unknown --inst-mode {args.inst_mode!r}; choose from {', '.join(INST_MODES)}")
        config = config.model_copy(update={"inst_mode": args.inst_mode})
    if args.sample_under is not None:  # validated as the config's own key is (TrainConfig's checks)
        config = with_override(config, args.config, f"--sample-under {args.sample_under}",
                               sample_under=args.sample_under)
    if args.ablation is not None:
        ablation_settings(args.ablation)  # fail early on an unknown row
        config = config.model_copy(update={"ablation": args.ablation})
    if args.max_steps is not None:
        key = config.stage
        config = config.model_copy(update={key: {**getattr(config, key), "max_steps": args.max_steps}})
    if config.init_adapter is not None:  # before any output exists: a bad adapter leaves nothing behind
        from pathlib import Path

        from graphthink.models import ModelError, check_adapter

        if not Path(config.init_adapter).is_dir():
            raise ModelError(f"{config.init_adapter}: no such adapter directory (an SFT run's adapter/)")
        check_adapter(Path(config.init_adapter))
    rows = [r for path in args.dataset for r in load_rows(path)]
    if config.stage == "grpo" and any(is_replan_row(r) for r in rows):
        raise ValueError("GRPO rewards plans of planner rows; the replanner rows (`graphthink dataset replan`) "
                         "train with --stage sft")
    if config.stage == "grpo" and config.prompt == "compact_rag":
        raise ValueError("prompt compact_rag trains with --stage sft: GRPO's prompts do not show each row its "
                         "retrieved examples")
    label = " + ".join(args.dataset)
    if config.stage == "sft":
        domain = load_domain(args.domain) if args.domain is not None else None  # None: each row its own
        result = train_sft(domain, rows, config, args.output, resume=args.resume, dataset_label=label)
    else:
        result = train(_grpo_domain(args.domain, rows), rows, config, args.output, resume=args.resume,
                       dataset_label=label)
    print(f"trained {result.steps} steps -> {result.model_dir} (metrics {result.metrics}"
          + (f", plot {result.plot})" if result.plot else ")"), file=sys.stderr)
    return 0


def _grpo_domain(path: str | None, rows: list[dict]):
    """GRPO's rewards check plans against one domain: `--domain`, else the one domain the rows name."""
    from graphthink.domain import load_domain, resource, row_domain

    if path is not None:
        return load_domain(path)
    named = sorted({row_domain(r) for r in rows})
    if len(named) > 1:
        raise ValueError(f"GRPO trains on one domain, and the rows name {len(named)}: {', '.join(named)}; "
                         "pass --domain, or train each domain's rows in its own run")
    return load_domain(resource(named[0]))
