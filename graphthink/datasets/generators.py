"""Dataset generators: ALFRED's 7 task types (train / valid_seen / valid_unseen), the long-horizon set and the
novel-task set. Deterministic for a seed; every row's GT plan is checked before it is kept."""

from __future__ import annotations

import random
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field

from tqdm import tqdm

from graphthink.datasets.rows import Row
from graphthink.datasets.scene import scene
from graphthink.datasets.tasks import TaskInstance, gt_plan, sample_args
from graphthink.datasets.world_check import run_in_semantics, run_in_world
from graphthink.domain import REPO_ROOT, load_domain
from graphthink.envs.alfred import AlfredWorld, classes, floor_plans

ALFRED = "domains/alfred.gt"
LONG = "domains/alfred_long.gt"
NOVEL = "domains/alfred_novel.gt"
ALFRED_TYPES = ("pick_and_place_simple", "pick_two_obj_and_place", "look_at_obj_in_light",
                "pick_clean_then_place_in_recep", "pick_heat_then_place_in_recep", "pick_cool_then_place_in_recep",
                "pick_and_place_with_movable_recep")
SPLITS = ("train", "valid_seen", "valid_unseen")
DEFAULT_N = {"train": 3500, "valid_seen": 820, "valid_unseen": 821, "long": 1396, "novel": 400}
SEED_BASE = {"train": 0, "valid_seen": 1_000_000, "valid_unseen": 2_000_000, "long": 3_000_000, "novel": 4_000_000}
HORIZON = {"long": (7, 12)}
MAX_TRIALS = 3


@dataclass(frozen=True)
class Spec:
    """What to generate: task types of one domain over some floor plans."""

    name: str  # train | valid_seen | valid_unseen | long | novel
    domain: str
    task_types: tuple[str, ...]
    floor_plans: tuple[str, ...]
    horizon: tuple[int, int] = (1, 64)
    world_check: bool = True


@dataclass
class Stats:
    kept: int = 0
    rejected: dict[str, int] = field(default_factory=dict)

    def reject(self, why: str) -> None:
        self.rejected[why] = self.rejected.get(why, 0) + 1


def split_floor_plans(split: str) -> tuple[str, ...]:
    """ALFRED's split: train and valid_seen on the train scenes, valid_unseen on scenes absent from train."""
    cls = classes()
    numbers = cls.test_scenes if split == "valid_unseen" else cls.train_scenes
    known = set(floor_plans())
    return tuple(f"FloorPlan{n}" for n in numbers if f"FloorPlan{n}" in known)


def spec_for(name: str) -> Spec:
    if name in SPLITS:
        return Spec(name, ALFRED, ALFRED_TYPES, split_floor_plans(name))
    domain = load_domain(REPO_ROOT / (LONG if name == "long" else NOVEL))
    base = set(load_domain(REPO_ROOT / ALFRED).task_by_name)
    types = tuple(t.name for t in domain.tasks if t.name not in base)
    if name == "long":
        return Spec(name, LONG, types, floor_plans(), HORIZON["long"])
    if name == "novel":
        return Spec(name, NOVEL, types, floor_plans())
    raise ValueError(f"unknown dataset '{name}' (choose from: {', '.join((*SPLITS, 'long', 'novel'))})")


def _rng(*parts: object) -> random.Random:
    return random.Random(zlib.crc32("|".join(map(str, parts)).encode()))


def make_row(spec: Spec, task_type: str, floor_plan: str, seed: int, rid: str, stats: Stats) -> Row | None:
    """One row, or None (with the reason counted) when the task is infeasible here or its plan fails."""
    domain_path = str(REPO_ROOT / spec.domain)
    sc = scene(domain_path, floor_plan)
    task = sc.domain.task_by_name[task_type]
    world = AlfredWorld.from_floor_plan(floor_plan, seed)
    rng = _rng(spec.name, rid, seed)
    args = sample_args(task, sc, world.counts(), rng)
    if args is None:
        stats.reject("no feasible objects")
        return None
    inst = TaskInstance(task, args)
    plan = gt_plan(inst, sc)
    if plan is None:
        stats.reject("no plan")
        return None
    if not spec.horizon[0] <= len(plan) <= spec.horizon[1]:
        stats.reject("horizon out of range")
        return None
    goal = inst.goal()
    if not run_in_semantics(sc.domain, sc.env_objects, plan, goal).success:
        stats.reject("semantics")
        return None
    if spec.world_check:
        check = run_in_world(sc.domain, floor_plan, seed, plan, task, args)
        if check.supported and not check.success:
            stats.reject(f"world: {check.message}")
            return None
    stats.kept += 1
    return Row(id=rid, domain=spec.domain, task_type=task_type, floor_plan=floor_plan, seed=seed,
               instruction=inst.instruction(rng), env_objects=sc.env_objects, gt_plan=[s.text() for s in plan],
               critical=[s.text() for s in inst.critical(plan)], goal=[g.to_json() for g in goal],
               horizon=len(plan), task_args=args)


def generate(spec: Spec, n: int, seed: int = 0, progress: bool = True, stats: Stats | None = None,
             max_tries: int = 60) -> Iterator[Row]:
    """`n` rows, task types round-robin, scenes and placements drawn from `seed`; one (scene, task, objects)
    appears at most MAX_TRIALS times in a set, each time with another object placement (as ALFRED's trials)."""
    stats = stats if stats is not None else Stats()
    rng = _rng("generate", spec.name, seed)
    seen: dict[tuple, int] = {}
    bar = tqdm(total=n, desc=f"dataset {spec.name}", unit="task", disable=not progress)
    produced = 0
    for i in range(n * max_tries):
        if produced >= n:
            break
        task_type = spec.task_types[produced % len(spec.task_types)]
        fp = rng.choice(spec.floor_plans)
        placement = SEED_BASE.get(spec.name, 5_000_000) + seed * 100_000 + i
        row = make_row(spec, task_type, fp, placement, f"{spec.name}-{produced:05d}", stats)
        if row is None:
            continue
        key = (row.floor_plan, row.task_type, tuple(sorted(row.task_args.items())))
        if seen.get(key, 0) >= MAX_TRIALS:
            stats.reject("duplicate")
            continue
        seen[key] = seen.get(key, 0) + 1
        produced += 1
        bar.update(1)
        yield row
    bar.close()
    if produced < n:
        raise RuntimeError(f"dataset {spec.name}: only {produced} of {n} tasks are feasible "
                           f"(rejections: {stats.rejected})")
