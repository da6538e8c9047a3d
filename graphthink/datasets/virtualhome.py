"""The VirtualHome task set: the executable programs shipped with virtualhome-eval that carry EAI goal annotations.

One task per program (342 in TrimmedTestScene1, 26 task families): instruction = the program's task name and
natural-language description, goal = EAI's `vh_goal` (node states, edges and actions of the final graph), GT =
the program (VirtualHome script) and its abstraction into domains/virtualhome.gt subtasks. The split is
deterministic and stratified by task family (a hash of the program id orders each family).

    from graphthink.datasets.virtualhome import load_tasks, split
    train, test = split(load_tasks())
"""

from __future__ import annotations

import hashlib
from collections import defaultdict
from collections.abc import Sequence
from functools import lru_cache

from pydantic import BaseModel, ConfigDict

from graphthink.envs.virtualhome.abstract import abstract_program
from graphthink.envs.virtualhome.goals import Goal
from graphthink.envs.virtualhome.resources import identifier, load_graphs, load_program, task_goals
from graphthink.plan import Step

TEST_FRACTION = 0.3


class VHTask(BaseModel):
    """One VirtualHome task (a shipped program with its goal)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    id: str  # program id, e.g. "27_2" (file27_2.txt / file27_2.json)
    family: str  # task name, e.g. "Wash clothes"
    instruction: str
    program: tuple[str, ...]  # GT VirtualHome script, ids normalised: [WALK] <kitchen_counter> (11)
    gt_plan: tuple[str, ...]  # the program abstracted into virtualhome.gt subtasks
    dropped: tuple[str, ...]  # script actions the abstraction has no subtask for
    goal: dict  # EAI vh_goal: {"goal": [...], "actions": [...]}
    objects: dict[str, tuple[int, ...]]  # classes the GT program touches -> their instance ids (program order)

    def goal_spec(self) -> Goal:
        return Goal.from_vh_goal(self.goal)

    def plan_steps(self) -> list[Step]:
        return [Step.parse(s) for s in self.gt_plan]  # type: ignore[misc]

    def object_ids(self) -> list[int]:
        """The program's instances and the goal's: GT knowledge (for goal literals and checks), never shown to
        the planner (it sees `envs.virtualhome.scene.scene_objects`)."""
        goal = self.goal_spec()
        ids = [i for v in self.objects.values() for i in v]
        ids += [g.id for g in goal.nodes] + [i for e in goal.edges for i in (e.from_id, e.to_id)]
        return list(dict.fromkeys(ids))

    def init_graph(self) -> dict:
        return load_graphs(self.id)["init_graph"]


def rooms_of(graph: dict) -> tuple[frozenset[str], str | None]:
    """(the scene's rooms, the room the agent starts in) as plan-level names."""
    rooms = {n["id"]: identifier(n["class_name"]) for n in graph["nodes"] if n["category"] == "Rooms"}
    char = next(n["id"] for n in graph["nodes"] if n["class_name"] == "character")
    start = next((rooms[e["to_id"]] for e in graph["edges"] if e["from_id"] == char
                  and e["relation_type"] == "INSIDE" and e["to_id"] in rooms), None)
    return frozenset(rooms.values()), start


def _instruction(name: str, description: str) -> str:
    text = description.strip()
    return f"{name.strip()}. {text}" if text else f"{name.strip()}."


@lru_cache(maxsize=1)
def _all_tasks() -> tuple[VHTask, ...]:
    out = []
    for family, programs in task_goals().items():
        for pid, ann in programs.items():
            name, description, script = load_program(pid)
            ab = abstract_program(script, *rooms_of(load_graphs(pid)["init_graph"]))
            out.append(VHTask(id=pid, family=family, instruction=_instruction(name, description), program=script,
                              gt_plan=tuple(s.text() for s in ab.steps), dropped=ab.dropped,
                              goal=ann["vh_goal"], objects=ab.objects))
    return tuple(sorted(out, key=lambda t: (t.family, t.id)))


def load_tasks(families: Sequence[str] | None = None) -> list[VHTask]:
    """Every annotated task (optionally only some families)."""
    tasks = list(_all_tasks())
    if families:
        unknown = set(families) - {t.family for t in tasks}
        if unknown:
            raise ValueError(f"unknown VirtualHome task family: {', '.join(sorted(unknown))}")
        tasks = [t for t in tasks if t.family in families]
    return tasks


def _order(task_id: str, seed: int) -> str:
    return hashlib.sha256(f"{seed}:{task_id}".encode()).hexdigest()


def split(tasks: Sequence[VHTask], test_fraction: float = TEST_FRACTION, seed: int = 0) -> tuple[list[VHTask],
                                                                                                  list[VHTask]]:
    """(train, test): per family, the `test_fraction` of programs first in hash order go to test (at least one
    when the family has two or more)."""
    by_family: dict[str, list[VHTask]] = defaultdict(list)
    for t in tasks:
        by_family[t.family].append(t)
    train, test = [], []
    for fam in sorted(by_family):
        items = sorted(by_family[fam], key=lambda t: _order(t.id, seed))
        k = max(1, round(len(items) * test_fraction)) if len(items) > 1 else 0
        test += items[:k]
        train += items[k:]
    return train, test


def subsample(tasks: Sequence[VHTask], n: int, seed: int = 0) -> list[VHTask]:
    """`n` tasks spread over the families (round-robin in hash order): a CPU-sized evaluation set."""
    by_family: dict[str, list[VHTask]] = defaultdict(list)
    for t in sorted(tasks, key=lambda t: _order(t.id, seed + 1)):
        by_family[t.family].append(t)
    out: list[VHTask] = []
    while len(out) < min(n, len(tasks)):
        for fam in sorted(by_family):
            if by_family[fam] and len(out) < n:
                out.append(by_family[fam].pop(0))
    return out
