"""Rule-based plan repair from the task graph and the scene graph (the fallback when the LLM's answer is
unusable; also the proposal a weak model is checked against). Every candidate is checked with
`check_revision` before it is returned.

Low-level error triggers:
- a portable object cannot be found: search inside closed containers that may hold it (`OpenObject(C)`
  before the failed subtask; a held object is put down first and picked up again), containers the scene
  graph knows first; with none left, look once more (perception may have missed it);
- a type the plan names is absent from the scene: replace it with the type the scene offers for the same
  words (the instruction's "table" -> the SideTable the scene graph holds; DeskLamp <-> FloorLamp).
Subtask-completion triggers:
- a remaining PutObject targets a receptacle absent from the scene or other than the one the instruction's
  words resolve to in the scene: replace it;
- the plan is finished but the scene graph shows the key object away from the instruction's receptacle: add
  PickupObject + PutObject.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from graphthink.memory.memory import SceneGraphMemory
from graphthink.plan import Step
from graphthink.replanning.check import check_revision
from graphthink.replanning.decision import LOW_LEVEL_ERROR, Trigger
from graphthink.semantics import bind
from graphthink.simulate import simulate
from gtdomain.ir import Domain

SURFACES = ("CounterTop", "DiningTable", "SideTable", "CoffeeTable", "Desk", "Shelf", "Dresser", "Bed", "Sofa")


@dataclass
class RuleState:
    """What the rules remember across calls of one episode: containers already opened, retries made."""

    searched: set[str] = field(default_factory=set)
    retried: set[str] = field(default_factory=set)
    proposed: dict[str, int] = field(default_factory=dict)  # container type -> OpenObject revisions proposed


@dataclass(frozen=True)
class Repair:
    verdict: str  # keep | revise | give_up
    plan: tuple[Step, ...]
    reason: str


@dataclass(frozen=True)
class RuleContext:
    domain: Domain
    memory: SceneGraphMemory
    env_objects: Mapping[str, Sequence[str]]
    plan: tuple[Step, ...]
    trigger: Trigger
    state: RuleState

    @property
    def done(self) -> tuple[Step, ...]:
        return self.plan[:self.trigger.resume]

    @property
    def rest(self) -> tuple[Step, ...]:
        return self.plan[self.trigger.resume:]

    @property
    def scene_types(self) -> frozenset[str]:
        return frozenset(n for names in self.env_objects.values() for n in names)

    def valid(self, revision: Sequence[Step]) -> bool:
        return not check_revision(self.domain, self.env_objects, self.done, revision)


def repair(ctx: RuleContext) -> Repair:
    if ctx.trigger.kind == LOW_LEVEL_ERROR:
        return _on_error(ctx)
    return _on_done(ctx)


# --- low-level errors ------------------------------------------------------------------------------------
def _on_error(ctx: RuleContext) -> Repair:
    t = ctx.trigger
    target = t.target or _main_object(ctx, t.subtask)
    if target and target not in ctx.scene_types:
        fixed = _substitute(ctx, ctx.rest, target)
        if fixed is not None:
            return fixed
    if target in ctx.memory.vocab.portable and target in ctx.scene_types:
        return _search(ctx, target)
    return Repair("give_up", ctx.rest, f"no rule repairs {t.error or 'this error'} on {t.subtask.text()}")


def _search(ctx: RuleContext, target: str) -> Repair:
    vocab, mem = ctx.memory.vocab, ctx.memory
    known = mem.closed_containers(able_to_hold=target)
    others = sorted(t for t in ctx.scene_types if t in vocab.closable and vocab.can_hold(t, target))
    held = _held(ctx)
    for box in dict.fromkeys([*known, *others]):
        # A type is searched again only while the scene graph knows more of its instances than were proposed.
        if box in ctx.state.searched and ctx.state.proposed.get(box, 0) >= len(mem.graph.of_type(box)):
            continue
        ctx.state.searched.add(box)
        ctx.state.proposed[box] = ctx.state.proposed.get(box, 0) + 1
        for prefix in _open_prefixes(ctx, box, held):
            revision = (*prefix, *ctx.rest)
            if ctx.valid(revision):
                where = "the scene graph's" if box in known else "a"
                return Repair("revise", revision, f"{target} not found: search inside {where} closed {box}")
    if target not in ctx.state.retried:
        ctx.state.retried.add(target)
        return Repair("revise", ctx.rest, f"{target} not found and no closed container left: look again")
    return Repair("give_up", ctx.rest, f"{target} not found anywhere, closed containers searched")


def _open_prefixes(ctx: RuleContext, box: str, held: str | None) -> list[tuple[Step, ...]]:
    out = [(Step("OpenObject", (box,)),)]
    if held:
        for place in _places_for(ctx, held):
            out.append((Step("PutObject", (held, place)), Step("OpenObject", (box,)), Step("PickupObject", (held,))))
    return out


def _places_for(ctx: RuleContext, obj: str) -> list[str]:
    return [r for r in SURFACES if r in ctx.scene_types and ctx.memory.vocab.can_hold(r, obj)][:2]


def _held(ctx: RuleContext) -> str | None:
    state = simulate(ctx.domain, ctx.env_objects, ctx.done).final
    return next((a[1] for a, _ in state.atoms if a[0] == "holding"), None)


def _main_object(ctx: RuleContext, step: Step) -> str:
    b = bind(ctx.domain, step).binding
    if b is None or not b.subtask.params:
        return step.args[0] if step.args else ""
    return b.values[b.subtask.params[0].name]


# --- substitution of a type the scene does not have ------------------------------------------------------
def alternatives(ctx: RuleContext, name: str, holding: str | None = None) -> list[str]:
    """Scene types that the same words denote as `name` (or serve the same purpose), best first: those the
    scene graph holds, then those the instruction mentions, then the rest."""
    vocab = ctx.memory.vocab
    same = {t for types in vocab.phrases.values() if name in types for t in types}
    same |= vocab.alternatives(name)
    cands = [t for t in sorted(same - {name}) if t in ctx.scene_types
             and (holding is None or vocab.can_hold(t, holding))]
    in_graph = ctx.memory.graph.types()
    mentioned = {t for _, types in ctx.memory.keys.mentions for t in types}
    return sorted(cands, key=lambda t: (t not in in_graph, t not in mentioned, t))


def _substitute(ctx: RuleContext, rest: Sequence[Step], name: str) -> Repair | None:
    holding = next((s.args[0] for s in rest if s.action == "PutObject" and len(s.args) > 1 and s.args[1] == name),
                   None)
    for alt in alternatives(ctx, name, holding):
        revision = tuple(Step(s.action, tuple(alt if a == name else a for a in s.args)) for s in rest)
        if ctx.valid(revision):
            return Repair("revise", revision, f"there is no {name} in this scene: use the {alt} it has")
    return None


# --- subtask completion ----------------------------------------------------------------------------------
def _on_done(ctx: RuleContext) -> Repair:
    rest = ctx.rest
    for step in rest:
        for name in step.args:
            if name not in ctx.scene_types and name in ctx.memory.vocab.all_types:
                fixed = _substitute(ctx, rest, name)
                if fixed is not None:
                    return fixed
    wanted = _mentioned_receptacles(ctx)
    puts = [s for s in rest if s.action == "PutObject" and len(s.args) == 2]
    if wanted and puts and not any(s.args[1] in wanted for s in puts):
        final = puts[-1]
        for alt in sorted(wanted):
            if alt in ctx.scene_types and ctx.memory.vocab.can_hold(alt, final.args[0]):
                revision = tuple(Step(s.action, (s.args[0], alt)) if s is final else s for s in rest)
                if ctx.valid(revision):
                    return Repair("revise", revision, f"the instruction's receptacle is the {alt} the scene has, "
                                                      f"not the {final.args[1]}")
    if not rest:
        return _goal_check(ctx, wanted)
    return Repair("keep", rest, "the plan agrees with the scene graph and the instruction")


def _mentioned_receptacles(ctx: RuleContext) -> set[str]:
    """Fixed receptacle types the instruction's words denote, present in the scene (the last such mention:
    instructions name the destination last)."""
    vocab = ctx.memory.vocab
    recs = [tuple(t for t in types if t in ctx.scene_types and t not in vocab.portable)
            for _, types in ctx.memory.keys.mentions]
    recs = [r for r in recs if r and not set(r) & set(ctx.memory.vocab.members("spec"))]
    return set(recs[-1]) if recs else set()


def _goal_check(ctx: RuleContext, wanted: set[str]) -> Repair:
    mem = ctx.memory
    objs = [t for _, types in mem.keys.mentions for t in types if t in mem.vocab.members("obj")]
    if not objs or not wanted:
        return Repair("keep", (), "plan finished")
    obj = objs[0]
    where = [mem.location_type(t) for t in (obj, obj + "Sliced")]
    where = [w for w in where if w is not None and w[1] not in mem.vocab.portable]
    if not where or any(w[1] in wanted for w in where):
        return Repair("keep", (), "plan finished; the scene graph agrees with the instruction")
    dest = sorted(wanted)[0]
    moved = next((t for t in (obj + "Sliced", obj) if mem.location_type(t) is not None), obj)
    revision = (Step("PickupObject", (moved,)), Step("PutObject", (moved, dest)))
    if ctx.valid(revision):
        return Repair("revise", revision, f"plan finished but the scene graph has the {moved} {where[0][0]} the "
                                          f"{where[0][1]}, not the {dest}")
    return Repair("keep", (), "plan finished")
