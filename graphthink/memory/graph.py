"""The scene graph: (subject, relation, object) triples between object instances, with node attributes.

Location relations (`in`, `on`, `held`) are exclusive per subject: an instance is in one place at a time, so
adding a new location for a subject replaces the old one. Attributes (`opened`, `is_on`, `hot`, ...) are
single-valued per node. `SceneGraph` is a plain mutable container; the filtering and conflict policy live in
`graphthink.memory.memory`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

AGENT = "agent"
LOCATION_RELATIONS = ("in", "on", "held")


@dataclass(frozen=True)
class Triple:
    subject: str
    relation: str
    object: str

    def text(self) -> str:
        return f"({self.subject}, {self.relation}, {self.object})"

    def to_json(self) -> list[str]:
        return [self.subject, self.relation, self.object]


@dataclass
class Node:
    """An object instance: its type, attributes, and when it was last observed or touched (a step counter)."""

    id: str
    type: str
    attrs: dict[str, object] = field(default_factory=dict)
    last_seen: int = 0
    key: bool = False


@dataclass(frozen=True)
class Change:
    """One edit of the graph, for the trace: `op` is add | remove | attr | node+ | node-."""

    op: str
    what: str
    reason: str = ""

    def text(self) -> str:
        return f"{self.op} {self.what}" + (f" ({self.reason})" if self.reason else "")


class SceneGraph:
    def __init__(self) -> None:
        self.nodes: dict[str, Node] = {}
        self._triples: set[Triple] = set()

    # --- queries -------------------------------------------------------------------------------------------
    @property
    def triples(self) -> tuple[Triple, ...]:
        return tuple(sorted(self._triples, key=lambda t: (t.subject, t.relation, t.object)))

    def __contains__(self, triple: Triple) -> bool:
        return triple in self._triples

    def location(self, subject: str) -> Triple | None:
        return next((t for t in self._triples if t.subject == subject and t.relation in LOCATION_RELATIONS), None)

    def about(self, node_id: str) -> tuple[Triple, ...]:
        return tuple(t for t in self.triples if node_id in (t.subject, t.object))

    def of_type(self, type_name: str) -> tuple[Node, ...]:
        return tuple(n for n in sorted(self.nodes.values(), key=lambda n: n.id) if n.type == type_name)

    def types(self) -> frozenset[str]:
        return frozenset(n.type for n in self.nodes.values())

    def contents(self, container: str) -> tuple[str, ...]:
        return tuple(sorted(t.subject for t in self._triples if t.object == container and t.relation in ("in", "on")))

    # --- edits (each returns the changes it made) --------------------------------------------------------
    def ensure_node(self, node_id: str, type_name: str, step: int, key: bool = False) -> list[Change]:
        node = self.nodes.get(node_id)
        if node is None:
            self.nodes[node_id] = Node(node_id, type_name, last_seen=step, key=key)
            return [Change("node+", f"{node_id}:{type_name}")]
        node.last_seen = max(node.last_seen, step)
        node.key = node.key or key
        return []

    def set_attr(self, node_id: str, name: str, value: object, reason: str = "") -> list[Change]:
        node = self.nodes[node_id]
        if node.attrs.get(name) == value:
            return []
        node.attrs[name] = value
        return [Change("attr", f"{node_id}.{name}={value}", reason)]

    def add(self, triple: Triple, reason: str = "") -> list[Change]:
        if triple in self._triples:
            return []
        changes = []
        if triple.relation in LOCATION_RELATIONS:
            old = self.location(triple.subject)
            if old is not None:
                changes += self.remove(old, f"replaced by {triple.text()}")
        self._triples.add(triple)
        return [*changes, Change("add", triple.text(), reason)]

    def remove(self, triple: Triple, reason: str = "") -> list[Change]:
        if triple not in self._triples:
            return []
        self._triples.discard(triple)
        return [Change("remove", triple.text(), reason)]

    def drop_node(self, node_id: str, reason: str = "") -> list[Change]:
        changes = [c for t in self.about(node_id) for c in self.remove(t, reason)]
        if node_id in self.nodes:
            del self.nodes[node_id]
            changes.append(Change("node-", node_id, reason))
        return changes

    def to_json(self) -> dict:
        return {
            "nodes": [{"id": n.id, "type": n.type, "key": n.key, "attrs": dict(sorted(n.attrs.items()))}
                      for n in sorted(self.nodes.values(), key=lambda n: n.id)],
            "triples": [t.to_json() for t in self.triples],
        }
