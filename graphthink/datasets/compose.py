"""Composed training tasks: one to three of ALFRED's 7 task types in one scene, joined in one instruction.

Training data for long-horizon skill that stays inside ALFRED's own task types (paper 4.3 keeps the long set
unseen): each part is sampled as the `train` split samples it, the parts bind distinct objects, their GT plans
are concatenated and the whole plan must reach every part's goal in the type-level semantics and in the world.
The joins are our own phrasing, not the long-horizon set's templates.
"""

from __future__ import annotations

import random
from collections.abc import Iterator, Sequence

from tqdm import tqdm

from graphthink.datasets.generators import ALFRED, ALFRED_TYPES, Stats, _rng, split_floor_plans
from graphthink.datasets.rows import Row
from graphthink.datasets.scene import scene
from graphthink.datasets.tasks import TaskInstance, _base, gt_plan, sample_args
from graphthink.datasets.text import render
from graphthink.datasets.world_check import run_in_semantics, world_supports
from graphthink.domain import resource
from graphthink.envs.alfred import AlfredWorld
from graphthink.executor import Executor

COMPOSED_TYPE = "composed"
JOINS_TWO = ("{0}, then {1}.", "{0}. After that, {1}.", "{0}. Also, {1}.", "{0}, and then {1}.")
JOINS_THREE = ("{0}, then {1}, and finally {2}.", "{0}. Next, {1}. Last, {2}.", "{0}, {1}, and then {2}.")
# Our own phrasings of the 7 types (beside each task's `say` templates in alfred.gt), drawn for half the parts:
# more ways to say one task, so that a planner trained on them reads instructions it has not seen verbatim.
PARAPHRASES: dict[str, tuple[str, ...]] = {
    "pick_and_place_simple": ("Bring {a o} to {the r}.", "Take {a o} over to {the r}.", "Set {a o} on {the r}.",
                              "Drop {a o} in {the r}."),
    "pick_two_obj_and_place": ("Bring two {o}s to {the r}.", "Set two {o}s on {the r}.",
                               "Put a couple of {o}s in {the r}."),
    "look_at_obj_in_light": ("Hold {a o} under {the s}.", "Inspect {a o} by the light of {the s}.",
                             "Take {a o} and switch on {the s}."),
    "pick_clean_then_place_in_recep": ("Put a washed {o} on {the r}.", "Clean {a o} and bring it to {the r}.",
                                       "Put a rinsed {o} in {the r}.", "Set a cleaned {o} on {the r}."),
    "pick_heat_then_place_in_recep": ("Put a heated {o} in {the r}.", "Cook {a o} and set it on {the r}.",
                                      "Bring a warm {o} to {the r}.", "Set a hot {o} on {the r}."),
    "pick_cool_then_place_in_recep": ("Put a chilled {o} in {the r}.", "Cool {a o} and bring it to {the r}.",
                                      "Set a cooled {o} on {the r}.", "Bring a cold {o} to {the r}."),
    "pick_and_place_with_movable_recep": ("Put {a m} with {a o} in it on {the r}.",
                                          "Place {a o} in {a m}, then set the {m} on {the r}.",
                                          "Bring {a o} in {a m} to {the r}.",
                                          "Put {a o} into {a m} and move the {m} to {the r}."),
}
SEED_BASE = 6_000_000
LAST_ONLY = ("look_at_obj_in_light",)  # ends holding the object: nothing can be picked up after it


def join_instructions(parts: Sequence[str], rng: random.Random) -> str:
    """One instruction from the parts' own: the first keeps its capital, the others start lower-case."""
    clauses = [p.strip().rstrip(".") for p in parts]
    clauses = [c if i == 0 else c[:1].lower() + c[1:] for i, c in enumerate(clauses)]
    return rng.choice(JOINS_TWO if len(parts) == 2 else JOINS_THREE).format(*clauses)


def compose_row(floor_plan: str, seed: int, k: int, rid: str, rng: random.Random, stats: Stats,
                paraphrase: float = 0.5) -> Row | None:
    """One composed row of `k` parts in `floor_plan`, or None (reason counted) when it cannot be built."""
    sc = scene(str(resource(ALFRED)), floor_plan)
    world = AlfredWorld.from_floor_plan(floor_plan, seed)
    types = rng.sample(ALFRED_TYPES, k)
    types.sort(key=lambda t: t in LAST_ONLY)
    if sum(t in LAST_ONLY for t in types) > 1:
        stats.reject("two parts end holding an object")
        return None
    parts: list[TaskInstance] = []
    plans = []
    taken: set[str] = set()
    for name in types:
        task = sc.domain.task_by_name[name]
        args = sample_args(task, sc, world.counts(), rng)
        if args is None or any(_base(sc, v) in taken for p, v in args.items()
                               if p != "s" and "obj" in next(q.classes for q in task.params if q.name == p)):
            stats.reject("no feasible distinct objects")
            return None
        inst = TaskInstance(task, args)
        plan = gt_plan(inst, sc)
        if plan is None:
            stats.reject("no plan")
            return None
        taken |= {_base(sc, v) for p, v in args.items()
                  if "obj" in next(q.classes for q in task.params if q.name == p)}
        parts.append(inst)
        plans.append(plan)
    steps = [s for plan in plans for s in plan]
    goal = tuple(g for inst in parts for g in inst.goal())
    if not run_in_semantics(sc.domain, sc.env_objects, steps, goal).success:
        stats.reject("semantics")
        return None
    if not world_supports(sc.domain, steps):
        stats.reject("world: unsupported actions")
        return None
    res = Executor(world, sc.domain).run_plan(steps)
    if not res.success or not all(world.check_goal(i.task, i.args).success for i in parts):
        stats.reject("world: goal not reached")
        return None
    stats.kept += 1
    said = [render(rng.choice(PARAPHRASES[i.task.name]), i.args) if paraphrase and rng.random() < paraphrase
            else i.instruction(rng) for i in parts]
    instruction = said[0] if len(said) == 1 else join_instructions(said, rng)
    critical = [s.text() for inst, plan in zip(parts, plans, strict=True) for s in inst.critical(plan)]
    return Row(id=rid, domain=ALFRED, task_type=COMPOSED_TYPE, floor_plan=floor_plan, seed=seed,
               instruction=instruction, env_objects=sc.env_objects, gt_plan=[s.text() for s in steps],
               critical=critical, goal=[g.to_json() for g in goal], horizon=len(steps),
               task_args={f"{j}.{p}": v for j, inst in enumerate(parts) for p, v in inst.args.items()})


def generate_composed(n: int, seed: int = 0, parts: tuple[int, ...] = (1, 2, 2, 3), progress: bool = True,
                      stats: Stats | None = None, max_tries: int = 40, paraphrase: float = 0.5) -> Iterator[Row]:
    """`n` rows on the train scenes with `parts` parts in turn; each part is said in our own phrasing with
    probability `paraphrase`, else with its task's templates; raises when fewer can be built."""
    stats = stats if stats is not None else Stats()
    rng = _rng("compose", seed)
    plans = split_floor_plans("train")
    seen: set[tuple] = set()
    produced = 0
    bar = tqdm(total=n, desc="dataset composed", unit="task", disable=not progress)
    for i in range(n * max_tries):
        if produced >= n:
            break
        row = compose_row(rng.choice(plans), SEED_BASE + seed * 100_000 + i, parts[produced % len(parts)],
                          f"composed-{produced:05d}", rng, stats, paraphrase)
        if row is None:
            continue
        key = (row.floor_plan, tuple(row.gt_plan))
        if key in seen:
            stats.reject("duplicate")
            continue
        seen.add(key)
        produced += 1
        bar.update(1)
        yield row
    bar.close()
    if produced < n:
        raise RuntimeError(f"dataset composed: only {produced} of {n} tasks could be built "
                           f"(rejections: {stats.rejected})")
