"""Training rows for a new skill: the task types a domain adds to domains/virtualhome.gt (examples/new_skill's
`get_dressed`) or to domains/alfred.gt (alfred_novel.gt's), over train-side scenes only.

    graphthink dataset skill --domain examples/new_skill/virtualhome_dress.gt --out data/dress.jsonl
    graphthink dataset skill --domain domains/alfred_novel.gt --n 400 --out data/novel_skills.jsonl

ALFRED: the datasets' generator (`generators.generate`) over ALFRED's train scenes, the new task types in turn,
placements drawn apart from every evaluation set's.

VirtualHome: for each new task type and each train program's start graph (the same house in the state that
program starts from), the task is bound to objects of the scene with its parameters' meta-classes; its
instruction is one of the task's `say` lines, its plan its critical subtasks bound to those objects. A row is
kept only if that plan reaches the task's goal in the domain's semantics and executes in the simulator. Its
goal (EAI style) is then derived from what the executed script changes in the scene graph
(`virtualhome_rows.derive_goal`), as for the unannotated programs. Test-split programs' graphs are never used,
and `hold_out` classes are never bound, so a planner trained on these rows can be tested on an object it never
saw the skill applied to.
"""

from __future__ import annotations

import random
import zlib
from collections.abc import Iterable, Iterator
from itertools import product

from tqdm import tqdm

from graphthink.datasets.generators import Spec, generate, split_floor_plans
from graphthink.datasets.rows import Row
from graphthink.datasets.tasks import TaskInstance
from graphthink.datasets.virtualhome import load_tasks, split
from graphthink.datasets.virtualhome_rows import derive_goal, program_task, to_row
from graphthink.domain import load_domain, resource
from graphthink.envs.virtualhome.goals import Goal
from graphthink.envs.virtualhome.resources import load_graphs
from graphthink.envs.virtualhome.runner import run_plan
from graphthink.envs.virtualhome.scene import scene_view
from graphthink.plan import Step
from graphthink.simulate import simulate
from gtdomain.ir import Domain, Param, TaskType

NO_GOAL = Goal.from_vh_goal({"goal": [], "actions": []})


BASES = {"alfred": "domains/alfred.gt", "virtualhome": "domains/virtualhome.gt"}


class SkillError(ValueError):
    """The domain adds no task type to its base, or a task type cannot be turned into rows."""


def base_of(domain: Domain) -> str:
    """Which shipped domain `domain` extends (`alfred` or `virtualhome`): the one whose subtasks it all has."""
    for name, path in BASES.items():
        if set(load_domain(resource(path)).subtask_by_name) <= set(domain.subtask_by_name):
            return name
    raise SkillError(f"domain '{domain.name}' extends neither {' nor '.join(BASES.values())}: skill rows are "
                     "written for a domain that adds task types to one of them")


def alfred_skill_rows(domain_path: str, tasks: Iterable[TaskType], n: int, seed: int = 0,
                      progress: bool = False) -> Iterator[Row]:
    """`n` rows of the ALFRED-based domain's new task types `tasks` (`new_task_types`) on ALFRED's train
    scenes."""
    types = tuple(t.name for t in tasks)
    return generate(Spec("skill", domain_path, types, split_floor_plans("train")), n, seed, progress=progress)


def new_task_types(domain: Domain, base: Domain) -> tuple[TaskType, ...]:
    """The task types `domain` declares that `base` does not. For VirtualHome, a task with a critical step whose
    argument the task does not bind (`_`) is refused: its plan would need a search that generator does not do
    (ALFRED's generator searches for every plan)."""
    new = tuple(t for t in domain.tasks if t.name not in base.task_by_name)
    if not new:
        raise SkillError(f"domain '{domain.name}' declares no task type beyond '{base.name}': add a `task` that "
                         "uses the new skill (see examples/new_skill/virtualhome_dress.gt)")
    if base.name != "virtualhome":
        return new
    for t in new:
        if not t.critical or any(a.kind == "any" for c in t.critical for a in c.args):
            raise SkillError(f"task '{t.name}': its critical subtasks must name every argument (no `_`), since "
                             "they are the rows' plans")
    return new


def check_hold_out(domain: Domain, tasks: Iterable[TaskType], hold_out: Iterable[str]) -> None:
    """Refuse a held-out name no parameter of `tasks` could bind (a typo would otherwise hold out nothing)."""
    members = {m.name: set(m.members) for m in domain.metaclasses}
    bindable = {o for t in tasks for p in t.params for c in p.classes for o in members.get(c, ())}
    unknown = sorted(set(hold_out) - bindable)
    if unknown:
        near = ", ".join(sorted(bindable)[:12])
        raise SkillError(f"--hold-out {','.join(unknown)}: not an object class the new task types bind "
                         f"(they bind: {near}{', ...' if len(bindable) > 12 else ''})")


def _rng(*parts: object) -> random.Random:
    return random.Random(zlib.crc32("|".join(map(str, parts)).encode()))


def _bindings(task: TaskType, env_objects: dict[str, list[str]], hold_out: frozenset[str]) -> Iterator[dict]:
    def candidates(p: Param) -> list[str]:
        shown = dict.fromkeys(o for c in p.classes for o in env_objects.get(c, ()) if o not in hold_out)
        return [p.default] if p.default is not None and p.default in shown else list(shown)

    choices = [candidates(p) for p in task.params]
    for values in product(*choices):
        if len(set(values)) == len(values):
            yield {p.name: v for p, v in zip(task.params, values, strict=True)}


def _plan(task: TaskType, args: dict[str, str]) -> list[Step]:
    return [Step(c.subtask, tuple(a.ground(args) for a in c.args)) for c in task.critical]


def skill_rows(domain: Domain, domain_path: str, tasks: Iterable[TaskType], per_binding: int = 2,
               hold_out: Iterable[str] = (), seed: int = 0, progress: bool = False) -> Iterator[Row]:
    """Rows of `domain`'s new task types `tasks` (`new_task_types`; see the module doc): for each binding (one
    object per parameter), at most `per_binding` rows, each on another train program's start graph, drawn by
    `seed`."""
    held = frozenset(hold_out)
    train = sorted(split(load_tasks())[0], key=lambda t: t.id)
    n = 0
    for task in tasks:
        done: dict[tuple, int] = {}
        order = sorted(train, key=lambda t: _rng(seed, task.name, t.id).random())
        for program in tqdm(order, desc=f"{task.name} scenes", unit="scene", disable=not progress):
            graph = load_graphs(program.id)["init_graph"]
            view = scene_view(domain, graph, [node["id"] for node in graph["nodes"]])
            for args in _bindings(task, view.env_objects, held):
                key = tuple(sorted(args.items()))
                if done.get(key, 0) >= per_binding:
                    continue
                steps = _plan(task, args)
                inst = TaskInstance(task, args)
                if not simulate(domain, view.env_objects, steps, inst.goal(), extra=view.initial).success:
                    continue
                run = run_plan(domain, steps, graph, NO_GOAL)
                goal = derive_goal(run.script, graph) if run.executable else None
                if goal is None:
                    continue
                spoken = {k: v.replace("_", " ") for k, v in args.items()}
                instruction = TaskInstance(task, spoken).instruction(_rng(seed, task.name, program.id, key))
                vh = program_task(program.id, task.description or task.name, instruction, run.script, goal)
                row = to_row(domain, domain_path, vh, f"skill-{n:04d}-{task.name}-{program.id}", steps)
                done[key] = done.get(key, 0) + 1
                n += 1
                yield row.model_copy(update={"task_type": task.name, "task_args": args})
