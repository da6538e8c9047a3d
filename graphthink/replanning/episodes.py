"""Episodes for the closed loop: from a dataset row, from the replanning benchmark set, or a free instruction."""

from __future__ import annotations

import argparse
from dataclasses import replace

from graphthink.datasets.rows import Row, check_rows, read_rows
from graphthink.envs.alfred import AlfredWorld, PerceptionNoise
from graphthink.instructions import match_task
from graphthink.loop import Episode
from graphthink.plan import Step
from graphthink.search import beam_plan, make_problem
from graphthink.simulate import GoalAtom
from gtdomain.ir import Domain


def parse_noise(text: str | None, seed: int) -> PerceptionNoise | None:
    if not text:
        return None
    try:
        miss, wrong = (float(x) for x in text.split(","))
    except ValueError:
        raise ValueError(f"--noise '{text}': expected two probabilities MISS,WRONG (e.g. 0.5,0.3)") from None
    if not (0 <= miss <= 1 and 0 <= wrong <= 1):
        raise ValueError(f"--noise '{text}': probabilities must lie in [0, 1]")
    return PerceptionNoise(miss, wrong, seed)


def from_row(row: Row, noise: PerceptionNoise | None = None, plan: tuple[Step, ...] | None = None) -> Episode:
    """A dataset row as an episode; the initial plan is the row's GT plan unless `plan` is given."""
    return Episode(row.id, row.instruction, row.floor_plan, row.seed, row.task_type, dict(row.task_args),
                   plan if plan is not None else tuple(row.plan_steps()), noise, "dataset")


def search_plan(domain: Domain, episode: Episode, width: int = 1) -> tuple[Step, ...]:
    """The task-graph search baseline's plan (beam search, myopic by design) for the episode's goal."""
    world = AlfredWorld.from_floor_plan(episode.floor_plan, episode.seed)
    task = domain.task_by_name[episode.task_type]
    goal = [GoalAtom(lit.ground(dict(episode.task_args)), lit.count, lit.positive) for lit in task.goal]
    res = beam_plan(make_problem(domain, world.env_objects(domain), goal), width=width)
    return tuple(res.plan or ())


def llm_plan(domain: Domain, instruction: str, env_objects: dict, strategy: str | None, model: str | None,
             constrained: bool, state_aware: bool = False) -> tuple[Step, ...]:
    from graphthink.models import default_strategy
    from graphthink.planner import Planner, make_backend

    planner = Planner(domain, make_backend(model=model), strategy=strategy or default_strategy(model),
                      constrained=constrained, state_aware=state_aware)
    result = planner.plan(instruction, env_objects)
    if not result.plan:
        why = "; ".join(e.feedback() for e in result.errors[:2]) or "the model's output held no step"
        raise ValueError(f"the LLM planner produced no usable plan after {result.iterations} attempt(s): {why}")
    return tuple(result.plan)


def episode_for(domain: Domain, args: argparse.Namespace) -> Episode:
    """The episode `graphthink run` asks for (see its options); ValueError with a one-line reason."""
    if args.instruction is not None:
        if args.planner not in (None, "llm"):
            raise ValueError("--instruction has no goal to search for: use --planner llm (the default)")
        world = AlfredWorld.from_floor_plan(args.floor_plan, args.seed)
        env = world.env_objects(domain)
        match = match_task(domain, args.instruction, env)  # a goal to check, when a task template fits
        plan = llm_plan(domain, args.instruction, env, args.strategy, args.model, args.constrained,
                        getattr(args, "state_aware", False))
        task_type, task_args = (match.task, dict(match.args)) if match is not None else ("", {})
        return Episode("instruction", args.instruction, args.floor_plan, args.seed, task_type, task_args, plan,
                       parse_noise(args.noise, args.seed), "free")
    if args.dataset:
        rows = [r for r in read_rows(args.dataset) if r.id == args.task]
        if not rows:
            raise ValueError(f"{args.dataset}: no task with id '{args.task}'")
        check_rows(domain, rows, args.dataset)
        episode = from_row(rows[0], parse_noise(args.noise, rows[0].seed))
    else:
        from graphthink.replanning.mismatch import CATEGORIES, find_task

        episode = find_task(args.task)
        if episode is None:
            raise ValueError(f"no task '{args.task}' in the replanning set (ids start with one of "
                             f"{', '.join(CATEGORIES)}; pass --dataset FILE for dataset rows)")
        if args.noise:
            episode = replace(episode, noise=parse_noise(args.noise, episode.seed))
    if args.planner == "search":
        episode = replace(episode, plan=search_plan(domain, episode))
    elif args.planner == "llm":
        env = AlfredWorld.from_floor_plan(episode.floor_plan, episode.seed).env_objects(domain)
        episode = replace(episode, plan=llm_plan(domain, episode.instruction, env, args.strategy, args.model,
                                                 args.constrained, getattr(args, "state_aware", False)))
    return episode


def closed_loop_row(domain: Domain, row: Row, plan: tuple[Step, ...] | None = None, ablation: str = "full",
                    backend=None, vocab=None, noise: PerceptionNoise | None = None):
    """Run a dataset row through the closed loop under a named ablation (for `graphthink eval`): the row's GT
    plan or a planner's `plan` as the initial plan; returns the loop's Trace (success, gc, replans, steps)."""
    from graphthink.loop import ablation as config
    from graphthink.loop import run_episode
    from graphthink.memory.vocab import Vocabulary
    from graphthink.replanning.replanner import Replanner

    return run_episode(domain, vocab or Vocabulary(domain), from_row(row, noise, plan), Replanner(domain, backend),
                       config(ablation))
