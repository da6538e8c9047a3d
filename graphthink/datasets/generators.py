"""Dataset generators: ALFRED's 7 task types (train / valid_seen / valid_unseen), the long-horizon set and the
novel-task set. Deterministic for a seed; every row's GT plan is checked before it is kept."""

from __future__ import annotations

import random
import zlib
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field

from tqdm import tqdm

from graphthink.datasets.rows import Row
from graphthink.datasets.scene import scene
from graphthink.datasets.tasks import TaskInstance, count_args, draw_tools, gt_plan, sample_args
from graphthink.datasets.world_check import run_in_semantics, run_in_world
from graphthink.domain import load_domain, resource
from graphthink.envs.alfred import AlfredWorld, classes, floor_plans
from graphthink.envs.alfred.world import INSTANCE_COUNTS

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
STALL = 1000  # candidates in a row that yield no row: the feasible tasks have run out


@dataclass(frozen=True)
class Spec:
    """What to generate: task types of one domain over some floor plans."""

    name: str  # train | valid_seen | valid_unseen | long | novel
    domain: str
    task_types: tuple[str, ...]
    floor_plans: tuple[str, ...]
    horizon: tuple[int, int] = (1, 64)
    world_check: bool = True
    draw_tools: bool = True  # each row's GT plans use one of the scene's tools drawn for it (tasks.draw_tools)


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
    domain = load_domain(resource(LONG if name == "long" else NOVEL))
    base = set(load_domain(resource(ALFRED)).task_by_name)
    types = tuple(t.name for t in domain.tasks if t.name not in base)
    if name == "long":
        return Spec(name, LONG, types, floor_plans(), HORIZON["long"])
    if name == "novel":
        return Spec(name, NOVEL, types, floor_plans())
    raise ValueError(f"unknown dataset '{name}' (choose from: {', '.join((*SPLITS, 'long', 'novel'))})")


def _rng(*parts: object) -> random.Random:
    return random.Random(zlib.crc32("|".join(map(str, parts)).encode()))


class CapacityError(RuntimeError):
    """Fewer distinct tasks exist than asked for."""


def _key(floor_plan: str, task_type: str, args: Mapping[str, str]) -> tuple:
    return floor_plan, task_type, tuple(sorted(args.items()))


def make_row(spec: Spec, task_type: str, floor_plan: str, seed: int, rid: str, stats: Stats,
             taken: Callable[[tuple], bool] = lambda key: False) -> Row | None:
    """One row, or None (with the reason counted) when the task is infeasible here, already used up (`taken`),
    already achieved in the initial world, or its plan fails."""
    domain_path = str(resource(spec.domain))
    sc = scene(domain_path, floor_plan)
    if spec.draw_tools:
        sc = draw_tools(sc, _rng("tools", floor_plan, seed))
    task = sc.domain.task_by_name[task_type]
    world = AlfredWorld.from_floor_plan(floor_plan, seed)
    rng = _rng(spec.name, rid, seed)
    args = sample_args(task, sc, world.counts(), rng)
    if args is None:
        stats.reject("no feasible objects")
        return None
    if taken(_key(floor_plan, task_type, args)):
        stats.reject("duplicate")
        return None
    if world.check_goal(task, args).success:
        stats.reject("goal holds initially")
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


def capacity(spec: Spec, need: int) -> dict[str, int]:
    """Distinct (scene, task, objects) combinations per task type whose goal is reachable at the type level,
    counted up to `need` per type (a cheap upper bound on what the generator can produce)."""
    out: dict[str, int] = {}
    domain_path = str(resource(spec.domain))
    for task_type in spec.task_types:
        total = 0
        for fp in spec.floor_plans:
            sc = scene(domain_path, fp)
            most = dict.fromkeys((n for names in sc.env_objects.values() for n in names), max(INSTANCE_COUNTS))
            total += count_args(sc.domain.task_by_name[task_type], sc, most, need - total)
            if total >= need:
                break
        out[task_type] = total
    return out


def generate(spec: Spec, n: int, seed: int = 0, progress: bool = True, stats: Stats | None = None,
             max_tries: int = 60) -> Iterator[Row]:
    """`n` rows, task types round-robin, scenes and placements drawn from `seed`; one (scene, task, objects)
    appears at most MAX_TRIALS times in a set, each time with another object placement (as ALFRED's trials).
    Raises CapacityError at once when fewer distinct tasks exist than `n` asks for, and when the candidates run
    out before `n` rows are kept."""
    stats = stats if stats is not None else Stats()
    types = spec.task_types
    need = {t: len(range(i, n, len(types))) for i, t in enumerate(types)}  # round-robin: rows of each type
    cap = capacity(spec, -(-max(need.values()) // MAX_TRIALS))
    possible = {t: c * MAX_TRIALS for t, c in cap.items()}
    if any(possible[t] < need[t] for t in types):
        most = min(possible[t] * len(types) + i for i, t in enumerate(types))
        short = ", ".join(f"{t}: {possible[t]}" for t in types if possible[t] < need[t])
        raise CapacityError(f"dataset {spec.name}: --n {n} is more than the {most} distinct tasks possible "
                            f"(each scene, task and objects at most {MAX_TRIALS} times, task types in turn; "
                            f"too few of {short})")
    rng = _rng("generate", spec.name, seed)
    seen: dict[tuple, int] = {}
    bar = tqdm(total=n, desc=f"dataset {spec.name}", unit="task", disable=not progress)
    produced, last = 0, 0
    for i in range(n * max_tries):
        if produced >= n or i - last > STALL:
            break
        task_type = spec.task_types[produced % len(spec.task_types)]
        fp = rng.choice(spec.floor_plans)
        placement = SEED_BASE.get(spec.name, 5_000_000) + seed * 100_000 + i
        row = make_row(spec, task_type, fp, placement, f"{spec.name}-{produced:05d}", stats,
                       lambda key: seen.get(key, 0) >= MAX_TRIALS)
        if row is None:
            continue
        key = _key(row.floor_plan, row.task_type, row.task_args)
        seen[key] = seen.get(key, 0) + 1
        produced, last = produced + 1, i
        bar.update(1)
        yield row
    bar.close()
    if produced < n:
        raise CapacityError(f"dataset {spec.name}: only {produced} of {n} tasks could be generated "
                            f"(rejections: {dict(sorted(stats.rejected.items()))})")
