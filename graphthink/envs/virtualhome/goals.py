"""Goals of VirtualHome tasks: node states, edges and actions of the final graph (EAI's `vh_goal`)."""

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

    def unmet(self, graph: dict, executed: Sequence[str]) -> list[str]:
        """The goal conditions `graph` (after `executed` script lines) does not satisfy, as text."""
        states = {n["id"]: set(n["states"]) for n in graph["nodes"]}
        edges = {(e["from_id"], e["relation_type"], e["to_id"]) for e in graph["edges"]}
        out = [n.text() for n in self.nodes if n.state not in states.get(n.id, ())]
        out += [e.text() for e in self.edges if (e.from_id, e.relation, e.to_id) not in edges]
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
