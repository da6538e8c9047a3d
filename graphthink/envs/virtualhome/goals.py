"""Goals of VirtualHome tasks: node states, edges and actions of the final graph (EAI's `vh_goal`).

EAI's goals name instances (`HOLDS_RH(65, 1000)`: the phone with id 1000). A plan over classes, grounded from
what the scene shows, cannot know which of three phones the annotator meant, so `unmet` has a class-level
reading too (`by_class=True`): the goal holds if some one-to-one choice of instances of the goal's classes
(the goal's own instances included) satisfies every condition.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class NodeGoal:
    id: int
    class_name: str
    state: str

    def text(self) -> str:
        return f"{self.state}({self.class_name}.{self.id})"


@dataclass(frozen=True)
class EdgeGoal:
    from_id: int
    relation: str
    to_id: int

    def text(self) -> str:
        return f"{self.relation}({self.from_id}, {self.to_id})"


@dataclass(frozen=True)
class ActionGoal:
    """Actions that must occur, in order, in the executed script; `|` separates alternatives (`LOOKAT|WATCH`)."""

    options: tuple[str, ...]

    def text(self) -> str:
        return "|".join(self.options)


@dataclass(frozen=True)
class Goal:
    nodes: tuple[NodeGoal, ...] = ()
    edges: tuple[EdgeGoal, ...] = ()
    actions: tuple[ActionGoal, ...] = ()

    @classmethod
    def from_vh_goal(cls, vh_goal: dict) -> Goal:
        nodes, edges = [], []
        for g in vh_goal.get("goal", []):
            if "state" in g:
                nodes.append(NodeGoal(int(g["id"]), g["class_name"], g["state"]))
            else:
                edges.append(EdgeGoal(int(g["from_id"]), g["relation_type"], int(g["to_id"])))
        actions = tuple(ActionGoal(tuple(a.upper().split("|"))) for a in vh_goal.get("actions", []))
        return cls(tuple(dict.fromkeys(nodes)), tuple(dict.fromkeys(edges)), actions)

    def to_json(self) -> dict:
        return {"goal": [{"id": n.id, "class_name": n.class_name, "state": n.state} for n in self.nodes]
                + [{"from_id": e.from_id, "relation_type": e.relation, "to_id": e.to_id} for e in self.edges],
                "actions": [a.text() for a in self.actions]}

    @property
    def size(self) -> int:
        return len(self.nodes) + len(self.edges) + len(self.actions)

    def unmet(self, graph: dict, executed: Sequence[str], by_class: bool = False) -> list[str]:
        """The goal conditions `graph` (after `executed` script lines) does not satisfy, as text; `by_class`:
        under the one-to-one choice of same-class instances that leaves the fewest unmet (see the module doc)."""
        states = {n["id"]: set(n["states"]) for n in graph["nodes"]}
        edges = {(e["from_id"], e["relation_type"], e["to_id"]) for e in graph["edges"]}
        pick = _best_assignment(self, graph, states, edges) if by_class else {}
        out = [n.text() for n in self.nodes if n.state not in states.get(pick.get(n.id, n.id), ())]
        out += [e.text() for e in self.edges
                if (pick.get(e.from_id, e.from_id), e.relation, pick.get(e.to_id, e.to_id)) not in edges]
        verbs = [line.split("]")[0].lstrip("[").upper() for line in executed]
        i = 0
        for a in self.actions:  # in order, as EAI's check_order_with_or
            while i < len(verbs) and verbs[i] not in a.options:
                i += 1
            if i == len(verbs):
                out.append("action " + a.text())
                i = len(verbs)
            else:
                i += 1
        return out


MAX_SEARCH = 20_000  # assignments tried before the best so far is taken (large dishwasher goals)


def _best_assignment(goal: Goal, graph: dict, states: dict[int, set[str]],
                     edges: set[tuple[int, str, int]]) -> dict[int, int]:
    """Goal instance -> scene instance of the same class, one-to-one, leaving the fewest conditions unmet
    (branch and bound; each goal instance tries itself first)."""
    cls = {n["id"]: n["class_name"] for n in graph["nodes"]}
    ids = list(dict.fromkeys([n.id for n in goal.nodes] + [i for e in goal.edges for i in (e.from_id, e.to_id)]))
    cands = {i: [i, *sorted(j for j, c in cls.items() if c == cls.get(i) and j != i)] if i in cls else [i]
             for i in ids}
    conds: list[tuple[tuple[int, ...], object]] = [((n.id,), n) for n in goal.nodes]
    conds += [((e.from_id, e.to_id), e) for e in goal.edges]
    due = {i: [c for ks, c in conds if i in ks and all(ids.index(k) <= ids.index(i) for k in ks)] for i in ids}

    def fails(c: object, a: dict[int, int]) -> bool:
        if isinstance(c, NodeGoal):
            return c.state not in states.get(a[c.id], ())
        assert isinstance(c, EdgeGoal)
        return (a[c.from_id], c.relation, a[c.to_id]) not in edges

    best: list = [len(conds) + 1, {}]
    tried = 0

    def search(k: int, a: dict[int, int], taken: set[int], bad: int) -> None:
        nonlocal tried
        if bad >= best[0] or tried > MAX_SEARCH:
            return
        if k == len(ids):
            best[0], best[1] = bad, dict(a)
            return
        i = ids[k]
        for j in cands[i]:
            if j in taken:
                continue
            tried += 1
            a[i] = j
            search(k + 1, a, taken | {j}, bad + sum(fails(c, a) for c in due[i]))
            del a[i]

    search(0, {}, set(), 0)
    return best[1]
