"""Task-aware scene-graph memory (paper 3.3): built online from observations and interactions.

Per observation: viewpoint capture (45° forward-view rule) -> candidate triples and attributes -> filtering by
task relevance and physical plausibility -> merge with conflict-aware correction. Conflicts are never kept:
a perceived location that contradicts the graph (or a key object missing from where the graph puts it) is
re-observed through the world's `reobserve` callback (another look from another viewpoint); the agreeing pair
wins and, without agreement, the uncertain entry is dropped. Interactions are authoritative and replace
outdated relations. The graph is bounded (`max_nodes`, the paper's "typically fewer than 20 in ALFRED").
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field

from graphthink.memory.graph import AGENT, Change, SceneGraph, Triple
from graphthink.memory.view import Pose, in_forward_view
from graphthink.memory.vocab import KeyObjects, Vocabulary

MAX_NODES = 20
INSIDE_TYPES = frozenset({"SinkBasin", "BathtubBasin", "GarbageCan", "LaundryHamper", "Bowl", "Cup", "Mug", "Pot",
                          "Pan"})


@dataclass(frozen=True)
class Sighting:
    """One perceived object instance: where it is (an instance id of its receptacle) and its visible state."""

    id: str
    type: str
    position: tuple[float, float] | None = None
    receptacle: str | None = None
    receptacle_type: str | None = None
    attrs: Mapping[str, object] = field(default_factory=dict)


@dataclass(frozen=True)
class Observation:
    """What the agent perceives at one moment. `covered`: receptacle ids whose contents are fully in view (an
    absent key object there is evidence against the graph)."""

    pose: Pose | None
    sightings: tuple[Sighting, ...] = ()
    covered: tuple[str, ...] = ()


Reobserve = Callable[[str], "Sighting | None"]


class SceneGraphMemory:
    def __init__(self, vocab: Vocabulary, keys: KeyObjects, max_nodes: int = MAX_NODES,
                 reobserve: Reobserve | None = None, viewpoint_rule: bool = True) -> None:
        self.vocab = vocab
        self.keys = keys
        self.max_nodes = max_nodes
        self.reobserve = reobserve
        self.viewpoint_rule = viewpoint_rule
        self.graph = SceneGraph()
        self.step = 0
        self.rejected: list[tuple[str, str]] = []  # (triple text, reason): the filter's log
        self._interacted: set[Triple] = set()
        self._names: dict[str, str] = {}

    # --- relevance -------------------------------------------------------------------------------------
    def is_key(self, type_name: str) -> bool:
        return type_name in self.keys.types

    def is_search_candidate(self, type_name: str) -> bool:
        """An openable receptacle that may hide a key object (kept so the replanner can search inside)."""
        return type_name in self.vocab.closable and any(
            self.vocab.can_hold(type_name, k) for k in self.keys.types if k in self.vocab.portable)

    def relation_for(self, receptacle_type: str) -> str:
        return "in" if receptacle_type in self.vocab.openable or receptacle_type in INSIDE_TYPES else "on"

    # --- observations ----------------------------------------------------------------------------------
    def observe(self, obs: Observation) -> list[Change]:
        self.step += 1
        changes: list[Change] = []
        seen = set()
        for s in obs.sightings:
            if self.viewpoint_rule and obs.pose is not None and not in_forward_view(obs.pose, s.position):
                continue
            seen.add(s.id)
            changes += self._merge_sighting(s)
        for rec in obs.covered:
            if rec not in seen:
                continue
            for sub in self.graph.contents(rec):
                if sub not in seen and self.graph.nodes.get(sub) and self.is_key(self.graph.nodes[sub].type):
                    changes += self._missing(sub, rec)
        return changes + self._prune()

    def _merge_sighting(self, s: Sighting) -> list[Change]:
        changes: list[Change] = []
        relevant = self.is_key(s.type) or self.is_search_candidate(s.type)
        if not relevant:
            return changes
        changes += self.graph.ensure_node(s.id, s.type, self.step, key=self.is_key(s.type))
        for name, value in sorted(s.attrs.items()):
            changes += self.graph.set_attr(s.id, name, value, "observed")
        if s.receptacle is None or s.receptacle_type is None or not self.is_key(s.type):
            return changes
        cand = Triple(s.id, self.relation_for(s.receptacle_type), s.receptacle)
        why = self.vocab.plausible(s.type, cand.relation, s.receptacle_type)
        if why:
            self.rejected.append((cand.text(), why))
            return changes
        old = self.graph.location(s.id)
        if old is not None and old != cand:
            return changes + self._resolve(s, cand, old)
        changes += self.graph.ensure_node(s.receptacle, s.receptacle_type, self.step)
        return changes + self.graph.add(cand, "observed")

    def _resolve(self, s: Sighting, cand: Triple, old: Triple) -> list[Change]:
        """A perceived location contradicts the graph: look again and keep only what two looks agree on.
        A location an interaction established stands unless the second look confirms the new one."""
        again = self.reobserve(s.id) if self.reobserve else None
        again_t = (Triple(s.id, self.relation_for(again.receptacle_type), again.receptacle)
                   if again is not None and again.receptacle and again.receptacle_type else None)
        if again_t == cand:
            self._interacted.discard(old)
            changes = self.graph.ensure_node(cand.object, s.receptacle_type or "", self.step)
            return changes + self.graph.add(cand, f"conflicts with {old.text()}: a second look confirmed it")
        if again_t == old or old in self._interacted:
            self.rejected.append((cand.text(), f"conflicts with {old.text()}, which " +
                                  ("a second look confirmed" if again_t == old else "an interaction established")))
            return []
        self.rejected.append((cand.text(), f"conflicts with {old.text()}; a second look did not settle it"))
        return self.graph.remove(old, f"conflict with {cand.text()} unresolved: dropped")

    def _missing(self, sub: str, rec: str) -> list[Change]:
        """A key object is not where the graph puts it: re-observe, then move or drop the relation."""
        loc = self.graph.location(sub)
        if loc is None or loc.relation == "held":
            return []
        again = self.reobserve(sub) if self.reobserve else None
        if again is not None and again.receptacle == rec:
            return []
        if again is not None and again.receptacle and again.receptacle_type:
            return self._merge_sighting(again)
        return self.graph.remove(loc, f"not seen at {rec}")

    # --- interactions (authoritative) ------------------------------------------------------------------
    def interact(self, action: str, target: str, target_type: str, receptacle: str | None = None,
                 receptacle_type: str | None = None) -> list[Change]:
        """Record a successful low-level interaction; it replaces whatever the graph said before."""
        self.step += 1
        key = self.is_key(target_type)
        if not (key or self.is_search_candidate(target_type) or (receptacle_type and self.is_key(receptacle_type))):
            return []
        changes = self.graph.ensure_node(target, target_type, self.step, key=key)
        if action == "PickupObject":
            changes += self._authoritative(Triple(target, "held", AGENT), "picked up")
        elif action == "PutObject" and receptacle and receptacle_type:
            changes += self.graph.ensure_node(receptacle, receptacle_type, self.step)
            changes += self._authoritative(Triple(target, self.relation_for(receptacle_type), receptacle), "put")
            if receptacle_type == "Fridge":
                changes += self.graph.set_attr(target, "cold", True, "put in the Fridge")
        elif action in ("OpenObject", "CloseObject"):
            changes += self.graph.set_attr(target, "opened", action == "OpenObject", action)
        elif action in ("ToggleObjectOn", "ToggleObjectOff"):
            on = action == "ToggleObjectOn"
            changes += self.graph.set_attr(target, "is_on", on, action)
            effect = {"Microwave": "hot", "Faucet": "clean"}.get(target_type)
            if on and effect:
                where = [target] if target_type == "Microwave" else [n.id for n in self.graph.of_type("SinkBasin")]
                for rec in where:
                    for sub in self.graph.contents(rec):
                        changes += self.graph.set_attr(sub, effect, True, f"{target_type} on")
        elif action == "SliceObject":
            changes += self.graph.set_attr(target, "sliced", True, "sliced")
        return changes + self._prune()

    def _authoritative(self, triple: Triple, reason: str) -> list[Change]:
        old = self.graph.location(triple.subject)
        if old is not None:
            self._interacted.discard(old)
        self._interacted.add(triple)
        return self.graph.add(triple, reason)

    # --- size bound ------------------------------------------------------------------------------------
    def _priority(self, node_id: str) -> tuple[int, int]:
        node = self.graph.nodes[node_id]
        holds_key = any(self.graph.nodes.get(s) is not None and self.graph.nodes[s].key
                        for s in self.graph.contents(node_id))
        portable_key = node.key and node.type in self.vocab.portable
        rank = 4 if portable_key else 3 if holds_key else 2 if node.key else 1
        return (rank, node.last_seen)

    def _prune(self) -> list[Change]:
        changes: list[Change] = []
        while len(self.graph.nodes) > self.max_nodes:
            victim = min(self.graph.nodes, key=lambda n: (*self._priority(n), n))
            changes += self.graph.drop_node(victim, f"bounded memory ({self.max_nodes} nodes)")
        return changes

    # --- reading -----------------------------------------------------------------------------------------
    def name(self, node_id: str) -> str:
        """A readable instance name (Apple_1) stable for the run."""
        if node_id == AGENT:
            return AGENT
        if node_id not in self._names:
            node = self.graph.nodes.get(node_id)
            base = node.type if node else node_id
            n = sum(1 for v in self._names.values() if v.rsplit("_", 1)[0] == base) + 1
            self._names[node_id] = f"{base}_{n}"
        return self._names[node_id]

    def lines(self) -> list[str]:
        """The graph as the replanner prompt shows it: triples, then node attributes."""
        out = [f"({self.name(t.subject)}, {t.relation}, {self.name(t.object)})" for t in self.graph.triples]
        for node in sorted(self.graph.nodes.values(), key=lambda n: self.name(n.id)):
            if node.attrs:
                attrs = ", ".join(f"{k}={v}" for k, v in sorted(node.attrs.items()))
                out.append(f"{self.name(node.id)}: {attrs}")
        return out

    def location_type(self, type_name: str) -> tuple[str, str] | None:
        """(relation, receptacle type) of the first instance of `type_name` the graph places somewhere."""
        for node in self.graph.of_type(type_name):
            loc = self.graph.location(node.id)
            if loc is not None:
                return loc.relation, (self.graph.nodes[loc.object].type if loc.object in self.graph.nodes else AGENT)
        return None

    def closed_containers(self, able_to_hold: str | None = None) -> list[str]:
        """Types of closed receptacles in the graph not searched yet (that may hold `able_to_hold`): types with
        fewer instances first (one OpenObject covers them), then the most recently seen."""
        out = []
        count = {t: len(self.graph.of_type(t)) for t in self.graph.types()}
        for node in sorted(self.graph.nodes.values(), key=lambda n: (count[n.type], -n.last_seen, n.id)):
            if node.type in self.vocab.closable and not node.attrs.get("opened") and not node.attrs.get("searched") \
                    and (able_to_hold is None or self.vocab.can_hold(node.type, able_to_hold)) \
                    and node.type not in out:
                out.append(node.type)
        return out

    def mark_searched(self, node_id: str) -> list[Change]:
        """The container `node_id` was opened and looked into."""
        if node_id not in self.graph.nodes:
            return []
        return list(self.graph.set_attr(node_id, "searched", True, "opened"))

    def to_json(self) -> dict:
        data = self.graph.to_json()
        data["names"] = {n: self.name(n) for n in self.graph.nodes}
        data["keys"] = self.keys.to_json()
        return data


def build_memory(vocab: Vocabulary, instruction: str, scene_types: Iterable[str] | None = None,
                 **kwargs) -> SceneGraphMemory:
    return SceneGraphMemory(vocab, vocab.key_objects(instruction, scene_types), **kwargs)
