"""VirtualHome tasks as dataset rows (docs/datasets.md's schema), with more train-side tasks to learn from.

    graphthink dataset virtualhome --split train --out data/vh_train.jsonl

Train side (`split="train"`): the train split's annotated programs; the shipped programs without EAI goal
annotations (178 of 520), their goal derived from the program's own effect on the scene graph in the simulator
(`derive_goal`); and augmented variants of both — another object of the same kind in the scene (`swap_class`:
the program rewritten onto another class with the same properties, its instruction too, its goal derived
again) and another order of independent subtasks (`reorder`: adjacent steps on disjoint objects swapped,
kept if the swapped plan still reaches the goal). Test side: the 105 test tasks as they are, nothing added.
Unannotated programs identical to a test program are left out, and so is every train-side task whose
instruction is a test task's (VirtualHome gives a few programs one description: train 229_1 and test 764_2).
Every row's GT plan is executed in the simulator and kept only if it reaches its goal (class level:
`Goal.unmet(by_class=True)`).

A row's `env_objects` is the planner's view (`scene.scene_objects`: the scene, not the GT program); `goal`
the goal's literals in the domain's names; `floor_plan` the VirtualHome scene; `seed` 0 (one scene graph per
program); `task_type` the task family as an identifier (`wash_clothes`).

`cross_domain_rows`: the same train side in a cross-domain layer's subtasks (domains/alfred_virtualhome.gt: each
plan rewritten by `transfer.to_cross_domain` as the GT-abstraction ceiling's cross-domain row does, kept only if
the rewritten plan still reaches the goal), the training data of the cross-domain row with VirtualHome data
(paper 4.5).
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from functools import cache, lru_cache
from itertools import chain

from graphthink.datasets.rows import Row
from graphthink.datasets.virtualhome import VHTask, load_tasks, rooms_of, split
from graphthink.envs.virtualhome.abstract import abstract_program, parse_line
from graphthink.envs.virtualhome.env import VirtualHomeEnv
from graphthink.envs.virtualhome.evaluate import planner_view
from graphthink.envs.virtualhome.resources import SCENE, identifier, load_graphs, load_program, program_dir, task_goals
from graphthink.envs.virtualhome.runner import run_plan
from graphthink.envs.virtualhome.scene import scene_objects, scene_view
from graphthink.envs.virtualhome.transfer import to_cross_domain
from graphthink.plan import Step
from graphthink.simulate import simulate
from gtdomain.ir import Domain

STATES = frozenset({"ON", "OFF", "OPEN", "CLOSED", "PLUGGED_IN", "PLUGGED_OUT", "CLEAN", "SITTING", "LYING"})
RELATIONS = frozenset({"ON", "INSIDE", "HOLDS_RH", "HOLDS_LH"})
# EAI's action goals (actions with no lasting effect on the graph), as the annotations group them
ACTION_GROUPS = {"LOOKAT": "LOOKAT|WATCH", "WATCH": "LOOKAT|WATCH", "READ": "READ", "TOUCH": "TOUCH|PUSH",
                 "PUSH": "TOUCH|PUSH", "TYPE": "TYPE", "DRINK": "DRINK", "WASH": "WASH|RINSE|SCRUB|WIPE",
                 "RINSE": "WASH|RINSE|SCRUB|WIPE", "SCRUB": "WASH|RINSE|SCRUB|WIPE", "WIPE": "WASH|RINSE|SCRUB|WIPE",
                 "SLEEP": "SLEEP", "POUR": "POUR"}
PROPERTY_FREE = frozenset({"MOVABLE"})  # properties that do not make two classes different kinds of object


@dataclass(frozen=True)
class Source:
    """Where a train-side task came from: `annotated`, `derived` (goal from the program's effect) or an
    augmentation of one (`swap:cup->mug`, `reorder:3`)."""

    kind: str
    task: VHTask


def _family_slug(family: str) -> str:
    return re.sub(r"\W+", "_", family.strip().lower()).strip("_")


def derive_goal(program: Sequence[str], graph: dict) -> dict | None:
    """EAI-style `vh_goal` from what `program` changes in `graph` (None if it does not execute or changes
    nothing): new states of the objects it names and of the agent, new ON / INSIDE / HOLDS edges from them
    (rooms left out), and its actions with no lasting effect (LOOKAT|WATCH, TOUCH|PUSH, ...), in order."""
    env = VirtualHomeEnv(graph)
    if not all(env.step(line).ok or env.history[-1].category == "additional_step" for line in program):
        return None
    touched = {i for line in program for _, i in parse_line(line)[1]} | {env.char_id}
    before, after = graph, env.graph()
    rooms = {n["id"] for n in after["nodes"] if n["category"] == "Rooms"}
    old_states = {n["id"]: set(n["states"]) for n in before["nodes"]}
    goal: list[dict] = [{"id": n["id"], "class_name": n["class_name"], "state": s}
                        for n in after["nodes"] if n["id"] in touched
                        for s in sorted(set(n["states"]) - old_states.get(n["id"], set())) if s in STATES]
    old_edges = {(e["from_id"], e["relation_type"], e["to_id"]) for e in before["edges"]}
    # the simulator lists edges in the order of its sets, which PYTHONHASHSEED changes: sorted, one file each run
    edges = sorted(after["edges"], key=lambda e: (e["from_id"], e["relation_type"], e["to_id"]))
    goal += [{"from_id": e["from_id"], "relation_type": e["relation_type"], "to_id": e["to_id"]}
             for e in edges if e["from_id"] in touched and e["to_id"] not in rooms
             and e["relation_type"] in RELATIONS and (e["from_id"], e["relation_type"], e["to_id"]) not in old_edges]
    actions = list(dict.fromkeys(ACTION_GROUPS[a] for a, _ in map(parse_line, env.executed()) if a in ACTION_GROUPS))
    if not goal and not actions:
        return None
    return {"goal": goal, "actions": actions}


def program_task(pid: str, family: str, instruction: str, program: tuple[str, ...], goal: dict) -> VHTask:
    """A task in program `pid`'s scene: `program` (script lines) abstracted into virtualhome.gt subtasks."""
    ab = abstract_program(program, *rooms_of(load_graphs(pid)["init_graph"]))
    return VHTask(id=pid, family=family, instruction=instruction, program=program,
                  gt_plan=tuple(s.text() for s in ab.steps), dropped=ab.dropped, goal=goal, objects=ab.objects)


def unannotated_tasks(exclude_scripts: set[tuple[str, ...]]) -> Iterator[VHTask]:
    """The shipped programs without EAI goals, each with its derived goal (programs in `exclude_scripts`, or
    that do not execute, left out)."""
    annotated = {pid for progs in task_goals().values() for pid in progs}
    for path in sorted(program_dir("executable_programs").glob("file*.txt")):
        pid = path.stem.removeprefix("file")
        if pid in annotated:
            continue
        name, description, script = load_program(pid)
        if script in exclude_scripts:
            continue
        goal = derive_goal(script, load_graphs(pid)["init_graph"])
        if goal is not None:
            text = f"{name.strip()}. {description.strip()}" if description.strip() else f"{name.strip()}."
            yield program_task(pid, name.strip(), text, script, goal)


def _properties(graph: dict) -> dict[str, frozenset[str]]:
    return {n["class_name"]: frozenset(n.get("properties", ())) - PROPERTY_FREE for n in graph["nodes"]}


def swap_class(task: VHTask) -> VHTask | None:
    """The task with its first grabbed class that the instruction names replaced by another class of the scene
    with the same properties (`cup` -> `mug`): program, instruction and derived goal rewritten; None if there is
    none or the rewritten program does not execute."""
    graph = task.init_graph()
    props = _properties(graph)
    words = task.instruction.lower()
    grabbed = [p[0] for a, ps in map(parse_line, task.program) if a == "GRAB" for p in ps[:1]]
    nodes = {n["class_name"]: n for n in graph["nodes"]}
    for ident in dict.fromkeys(grabbed):
        old = next((c for c in nodes if identifier(c) == ident), None)
        spoken = old.replace("_", " ") if old else ""
        if old is None or not re.search(rf"\b{re.escape(spoken)}\b", words):
            continue
        used = {identifier(c) for c in task.objects}
        others = sorted(c for c, p in props.items() if p == props[old] and c != old and identifier(c) not in used)
        if not others:
            continue
        new = others[0]
        pattern = re.compile(rf"<{re.escape(old)}> \((\d+)\)")
        ids = {int(i) for line in task.program for i in pattern.findall(line)}
        target = next(n["id"] for n in graph["nodes"] if n["class_name"] == new)
        if len(ids) != 1:
            continue  # several instances of the class: no one-to-one rewrite
        program = tuple(pattern.sub(f"<{new}> ({target})", line) for line in task.program)
        goal = derive_goal(program, graph)
        if goal is None:
            continue
        instruction = re.sub(rf"\b{re.escape(spoken)}\b", new.replace("_", " "), task.instruction,
                             flags=re.IGNORECASE)
        return program_task(task.id, task.family, instruction, program, goal)
    return None


def independent(a: Step, b: Step) -> bool:
    """Two adjacent steps on disjoint objects, neither a walk, turn or posture change (whose order matters)."""
    fixed = {"Walk", "TurnTo", "Sit", "Lie", "StandUp", "Sleep"}
    return a.action not in fixed and b.action not in fixed and bool(a.args) and bool(b.args) \
        and not set(a.args) & set(b.args)


def reorder(domain: Domain, task: VHTask) -> tuple[Step, ...] | None:
    """The GT plan with its first pair of adjacent independent steps swapped, if the result is still a path of
    the task graph and executes to the goal (class level) in the simulator."""
    steps = task.plan_steps()
    env_objects, initial = planner_view(domain, task)
    for i in range(len(steps) - 1):
        if independent(steps[i], steps[i + 1]):
            swapped = (*steps[:i], steps[i + 1], steps[i], *steps[i + 2:])
            if simulate(domain, env_objects, swapped, extra=initial).graph_ok and _reaches(domain, task, swapped):
                return swapped
    return None


def _reaches(domain: Domain, task: VHTask, steps: Sequence[Step]) -> bool:
    run = run_plan(domain, steps, task.init_graph(), task.goal_spec())
    return run.success or run.class_success


def critical_steps(domain: Domain, steps: Sequence[Step], goal: Sequence[tuple[str, ...]]) -> list[str]:
    """The plan's steps whose effects establish a goal literal (the last one for each), in plan order."""
    want = set(goal)
    last: dict[tuple[str, ...], int] = {}
    for i, step in enumerate(steps):
        sub = domain.subtask_by_name.get(step.action)
        if sub is None:
            continue
        values = {p.name: a for p, a in zip(sub.params, step.args, strict=False)}
        for lit in sub.post:
            atom = (lit.predicate, *(values.get(t.text(), t.text()) for t in lit.args))
            if lit.positive and atom in want:
                last[atom] = i
    return [steps[i].text() for i in sorted(set(last.values()))]


def to_row(domain: Domain, domain_path: str, task: VHTask, row_id: str,
           steps: Sequence[Step] | None = None) -> Row:
    """One dataset row of `task` (with `steps` in place of its GT plan when given)."""
    steps = list(steps if steps is not None else task.plan_steps())
    graph = task.init_graph()
    shown = scene_view(domain, graph, scene_objects(graph, task.instruction))
    goal = scene_view(domain, graph, task.object_ids(), task.goal_spec()).goal
    return Row(id=row_id, domain=domain_path, task_type=_family_slug(task.family),
               floor_plan=SCENE.removesuffix("_graph"), seed=0, instruction=task.instruction,
               env_objects=shown.env_objects, gt_plan=[s.text() for s in steps],
               critical=critical_steps(domain, steps, [g.atom for g in goal if g.positive]),
               goal=[g.to_json() for g in goal], horizon=len(steps), task_args={},
               initial=[list(a) for a in shown.initial])


def train_sources(domain: Domain, augment: bool = True) -> Iterator[tuple[Source, tuple[Step, ...] | None]]:
    """(source, plan or None for the task's own GT plan) of every train-side task, each checked in the
    simulator."""
    train, test = split(load_tasks())
    test_texts = {t.instruction for t in test}  # VirtualHome gives some programs one description: 229_1, 764_2
    base = chain((Source("annotated", t) for t in train),
                 (Source("derived", t) for t in unannotated_tasks({t.program for t in test})))
    for src in base:
        if src.task.instruction in test_texts or not _reaches(domain, src.task, src.task.plan_steps()):
            continue
        yield src, None
        if not augment:
            continue
        swapped = swap_class(src.task)
        if swapped is not None and swapped.instruction not in test_texts and \
                _reaches(domain, swapped, swapped.plan_steps()):
            yield Source(f"{src.kind}+swap", swapped), None
        order = reorder(domain, src.task)
        if order is not None:
            yield Source(f"{src.kind}+reorder", src.task), order


_TRAIN_ID = re.compile(r"vh-train-\d+-(?P<task>[^-]+)-(?P<kind>annotated|derived)(?P<aug>\+swap|\+reorder)?")


@cache
def _train_side_bases() -> dict[tuple[str, str], VHTask]:
    train, test = split(load_tasks())
    bases = {(t.id, "annotated"): t for t in train}
    bases.update({(t.id, "derived"): t for t in unannotated_tasks({t.program for t in test})})
    return bases


def train_row_source(row_id: str) -> str | None:
    """The program id of a train-side row (`vh-train-0012-7_1-annotated+swap` -> `7_1`), None for another id."""
    m = _TRAIN_ID.fullmatch(row_id)
    return m["task"] if m else None


@lru_cache(maxsize=1024)
def train_side_task(row_id: str) -> VHTask | None:
    """The task a train-side row of `rows(..., "train")` was made from, found again from the row's id: its scene
    graph and goal, what the simulator judges a plan against (a `+reorder` row is its task with another plan);
    None for an id of another form."""
    m = _TRAIN_ID.fullmatch(row_id)
    base = _train_side_bases().get((m["task"], m["kind"])) if m else None
    if base is None or m["aug"] != "+swap":
        return base
    return swap_class(base)


def rows(domain: Domain, domain_path: str, which: str, augment: bool = True) -> Iterator[Row]:
    """Rows of the train side (see the module doc) or of the test split as it is."""
    if which == "test":
        for t in split(load_tasks())[1]:
            yield to_row(domain, domain_path, t, f"vh-test-{t.id}")
        return
    for n, (src, steps) in enumerate(train_sources(domain, augment)):
        yield to_row(domain, domain_path, src.task, f"vh-train-{n:04d}-{src.task.id}-{src.kind}", steps)


def cross_domain_rows(source: Domain, domain: Domain, domain_path: str, augment: bool = True) -> Iterator[Row]:
    """The train side (found and checked in `source`, domains/virtualhome.gt) with each plan rewritten into
    `domain`'s subtasks (steps without a counterpart dropped: a walk is part of each ALFRED subtask's
    translation); a row is kept when the rewritten plan still reaches the goal there."""
    for n, (src, steps) in enumerate(train_sources(source, augment)):
        plan, _ = to_cross_domain(domain, steps if steps is not None else src.task.plan_steps())
        if plan and _reaches(domain, src.task, plan):
            yield to_row(domain, domain_path, src.task, f"vh-train-{n:04d}-{src.task.id}-{src.kind}", plan)
