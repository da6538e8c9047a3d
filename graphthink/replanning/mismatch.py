"""Tasks whose first plan goes wrong in ways only the world reveals (the replanning benchmark set).

Built from the datasets generator's pieces (scenes, goal reachability, GT plans by search, instruction
templates) and the world's seeded placement and perception noise. Four categories:

- hidden: every instance of the task's object lies inside a closed Fridge or Microwave (the world's seeded
  placement, scanned over seeds; the scene has one such container). The first plan is the GT plan: right at
  the type level, but the low-level search (which does not open containers) cannot find the object.
- absent: the instruction names the receptacle by a word several types share ("the table", "the lamp");
  the first plan reads it as a sibling type the scene lacks (DiningTable for a scene with a SideTable; a
  DeskLamp for a FloorLamp): the GT plan with that one argument swapped.
- misaligned: the same words, but the first plan's receptacle exists (the CounterTop where "the table" is the
  scene's DiningTable): the plan runs without an error and misses the goal (the paper's microwave-table case).
- noise: ordinary tasks in a world with seeded perception noise (missed detections, wrong relations).

Every task is solvable: its GT plan succeeds in the noiseless world (hidden: with the executor's default
policy, which opens containers while searching; the others: with the loop's policy, which does not).
"""

from __future__ import annotations

import random
import re
from collections.abc import Iterator
from dataclasses import dataclass, replace

from graphthink.datasets.scene import Scene, scene
from graphthink.datasets.tasks import TaskInstance, gt_plan
from graphthink.datasets.text import words
from graphthink.domain import DEFAULT_DOMAIN
from graphthink.envs.alfred import AlfredWorld, PerceptionNoise, floor_plans
from graphthink.loop import Episode, LoopConfig, make_executor
from graphthink.plan import Step
from gtdomain.ir import TaskType

CATEGORIES = ("hidden", "absent", "misaligned", "noise")
HIDING = ("Fridge", "Microwave")
FAMILIES = {"table": ("DiningTable", "SideTable", "CoffeeTable"), "lamp": ("DeskLamp", "FloorLamp")}
NOISE = (0.5, 0.3)  # miss, wrong_relation
PLACE_TASKS = ("pick_and_place_simple", "pick_heat_then_place_in_recep", "pick_cool_then_place_in_recep",
               "pick_clean_then_place_in_recep")


@dataclass(frozen=True)
class _Draft:
    task: TaskType
    args: dict[str, str]
    floor_plan: str
    seed: int
    plan: list[Step]


def _goal_reachable(task: TaskType, args: dict[str, str], sc: Scene) -> bool:
    """Every positive goal literal whose parameters are all bound is reachable in the scene."""
    return all(lit.ground(args) in sc.reachable for lit in task.goal
               if lit.positive and all(t.kind != "param" or t.value in args for t in lit.args))


def _bind(task: TaskType, fixed: dict[str, str], sc: Scene, rng: random.Random) -> dict[str, str] | None:
    """Fill the task's other parameters with scene objects so that the goal is reachable."""
    values = dict(fixed)
    for prm in task.params:
        if prm.name in values:
            continue
        pool = sorted({n for c in prm.classes for n in sc.env_objects.get(c, ())} - set(values.values()))
        if prm.default is not None and prm.default in pool:
            pool = [prm.default]
        rng.shuffle(pool)
        values[prm.name] = next((n for n in pool if _goal_reachable(task, {**values, prm.name: n}, sc)), "")
        if not values[prm.name]:
            return None
    return values if _goal_reachable(task, values, sc) else None


def _solvable(d: _Draft, search_closed: bool = False) -> bool:
    """The GT plan succeeds in the noiseless world under the loop's low-level policy (`search_closed=False`)
    or the executor's default one, which also opens closed containers while searching."""
    world = AlfredWorld.from_floor_plan(d.floor_plan, d.seed)
    executor = make_executor(world, scene(str(DEFAULT_DOMAIN), d.floor_plan).domain,
                             LoopConfig(search_closed=search_closed))
    return executor.run_plan(d.plan, task=d.task, args=d.args).success


def _draft(task: TaskType, fixed: dict[str, str], fp: str, seed: int, rng: random.Random) -> _Draft | None:
    sc = scene(str(DEFAULT_DOMAIN), fp)
    args = _bind(task, fixed, sc, rng)
    if args is None:
        return None
    plan = gt_plan(TaskInstance(task, args), sc)
    return None if plan is None else _Draft(task, args, fp, seed, plan)


def _hidden_types(world: AlfredWorld) -> list[str]:
    """Object types all of whose instances are inside a closed container of a single-instance HIDING type."""
    out = []
    for t in sorted({o.type for o in world.objects.values()}):
        boxes = set()
        for iid in world.instances(t):
            host = next((a for a in world.ancestors(iid) if a in world.receptacles), None)
            boxes.add(world.type_of(host) if host else "")
        if len(boxes) == 1 and (box := boxes.pop()) in HIDING and len(world.instances(box)) == 1:
            out.append(t)
    return out


def _hidden(rng: random.Random, domain_tasks: dict[str, TaskType]) -> Iterator[Episode]:
    for seed in range(40):
        for fp in floor_plans():
            world = AlfredWorld.from_floor_plan(fp, seed)
            for t in _hidden_types(world):
                task = domain_tasks[rng.choice(PLACE_TASKS)]
                d = _draft(task, {"o": t}, fp, seed, rng)
                if d is not None and _solvable(d, search_closed=True):
                    yield _episode("hidden", d, rng, d.plan)


def _family_word(instruction: str, name: str, family: str) -> str | None:
    phrase = words(name)
    if not re.search(rf"\b{re.escape(phrase)}\b", instruction, re.IGNORECASE):
        return None
    return re.sub(rf"\b{re.escape(phrase)}\b", family, instruction, flags=re.IGNORECASE)


def _swapped(plan: list[Step], old: str, new: str) -> tuple[Step, ...]:
    return tuple(Step(s.action, tuple(new if a == old else a for a in s.args)) for s in plan)


def _words_cases(category: str, family: str, rng: random.Random,
                 domain_tasks: dict[str, TaskType]) -> Iterator[Episode]:
    members = FAMILIES[family]
    for seed in range(12):
        for fp in floor_plans():
            sc = scene(str(DEFAULT_DOMAIN), fp)
            present = {n for ns in sc.env_objects.values() for n in ns}
            here = [m for m in members if m in present]
            if len(here) != 1:  # the family word must name exactly one thing in this scene
                continue
            real = here[0]
            if category == "absent":
                wrong = next((m for m in members if m not in present), None)
            else:
                wrong = "CounterTop" if family == "table" and "CounterTop" in present else None
            if wrong is None:
                continue
            if family == "lamp":
                task, fixed = domain_tasks["look_at_obj_in_light"], {"s": real}
            else:
                task, fixed = domain_tasks[rng.choice(PLACE_TASKS)], {"r": real}
            d = _draft(task, fixed, fp, seed, rng)
            if d is None or not _solvable(d):
                continue
            ep = _episode(category, d, rng, _swapped(d.plan, real, wrong))
            text = _family_word(ep.instruction, real, family)
            if text is not None:
                yield replace(ep, instruction=text)


def _interleave(*gens: Iterator[Episode]) -> Iterator[Episode]:
    """Alternate between generators (balanced families) until all are exhausted."""
    live = list(gens)
    while live:
        for g in list(live):
            item = next(g, None)
            if item is None:
                live.remove(g)
            else:
                yield item


def _noise(rng: random.Random, domain_tasks: dict[str, TaskType]) -> Iterator[Episode]:
    names = sorted(domain_tasks)
    for seed in range(10):
        for fp in floor_plans():
            task = domain_tasks[rng.choice(names)]
            d = _draft(task, {}, fp, seed, rng)
            noise = PerceptionNoise(NOISE[0], NOISE[1], seed)
            if d is not None and _solvable(d):
                yield replace(_episode("noise", d, rng, d.plan), noise=noise)


def _episode(category: str, d: _Draft, rng: random.Random, plan) -> Episode:
    text = TaskInstance(d.task, d.args).instruction(rng)
    return Episode(f"{category}-{d.floor_plan}-{d.seed}-{d.task.name}-{'-'.join(d.args.values())}", text,
                   d.floor_plan, d.seed, d.task.name, dict(d.args), tuple(plan), None, category)


def find_task(task_id: str, per_category: int = 60) -> Episode | None:
    """The task with this id in the benchmark set (only its category is generated)."""
    category = task_id.split("-", 1)[0]
    if category not in CATEGORIES:
        return None
    return next((e for e in mismatch_tasks(per_category, categories=(category,)) if e.id == task_id), None)


def mismatch_tasks(per_category: int = 60, seed: int = 0,
                   categories: tuple[str, ...] = CATEGORIES) -> list[Episode]:
    """`per_category` tasks of each category (deterministic for a seed), ids unique."""
    domain = scene(str(DEFAULT_DOMAIN), floor_plans()[0]).domain
    tasks = dict(domain.task_by_name)
    out: list[Episode] = []
    for category in categories:
        rng = random.Random(f"{seed}|{category}")
        if category == "hidden":
            gen = _hidden(rng, tasks)
        elif category == "noise":
            gen = _noise(rng, tasks)
        else:
            gen = _interleave(*(_words_cases(category, f, rng, tasks) for f in FAMILIES))
        seen: set[str] = set()
        for ep in gen:
            if ep.id in seen:
                continue
            seen.add(ep.id)
            out.append(ep)
            if len(seen) >= per_category:
                break
    return out
