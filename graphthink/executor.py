"""The memory-aware low-level policy (paper 3.2): subtasks -> translation table -> grounded low-level actions.

    ex = Executor(world, domain)                       # memory on; Executor(world, memory=False) for the ablation
    res = ex.run_plan([Step("PickupObject", ("Apple",)), Step("PutObject", ("Apple", "CounterTop"))],
                      task=domain.task_by_name["pick_and_place_simple"], args={"o": "Apple", "r": "CounterTop"})
    res.success, res.steps_done, res.events, res.low_level_trace, res.goal.gc
    # or one subtask at a time (what the replanner drives): ex.run_subtask(step) -> SubtaskResult

Each subtask expands through `domain.translations["alfred"]` (e.g. HeatObject(o, s) => GotoLocation(s);
OpenObject(s); PutObject(o, s); ...). Types are grounded on perceived instances: GotoLocation(Apple) finds
an apple (from memory, else by searching the receptacles that can hold one, opening closed ones to look
inside); the object a subtask starts with in hand is the one it puts, heats and picks up again.

Memory (on by default) is what the paper's ablation removes: positions of task-related objects seen on the
way are cached and used instead of re-exploring; instance-level records keep the objects a plan has already
placed out of later PickupObject steps of the same type, and send a second PutObject(x, r) to the same r
instance. Without it the agent takes the first instance in view and the nearest receptacle.

Recoverable problems stay in the policy (bounded): search the next location, open a closed container to look
inside or to put into it, skip an Open/Close that is already done inside a longer expansion. Everything else
becomes an ExecutionEvent (kind, subtask index, message, observation) for the replanner.
"""

from __future__ import annotations

import random
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from graphthink.envs.alfred.types import (
    AFFORDANCE,
    CLOSE,
    GOTO,
    HALLUCINATION,
    INVALID,
    NOT_VISIBLE,
    OPEN,
    PICKUP,
    PUT,
    Action,
    Feedback,
    GoalReport,
    Observation,
)
from graphthink.envs.alfred.world import AlfredWorld
from graphthink.plan import Step
from graphthink.semantics import Binding, bind
from graphthink.simulate import simulate
from gtdomain.ir import Domain, TaskType

PUT_SUBTASK, PUTPICK_SUBTASK = "PutObject", "PutPickObject"  # subtasks whose last argument is a destination

# Event kinds.
LOW_LEVEL_ERROR = "low_level_error"  # the world refused an action the policy cannot repair
NOT_FOUND = "not_found"  # the object exists but the bounded search did not find a usable instance
EFFECT_MISSING = "effect_missing"  # the actions ran but the subtask's effect did not happen (e.g. not heatable)
BUDGET = "budget"  # the step budget ran out
BAD_STEP = "bad_step"  # the step does not bind to a subtask (unknown name, wrong arity, no translation)
_CHECKED_EFFECTS = ("hot", "cold", "clean", "sliced", "is_on")

# Failure categories of a plan (the paper's error rates: MSR missing step, WTR wrong transfer/order, AER
# affordance), from the failing event and the domain's preconditions.
MISSING_STEP, WRONG_ORDER, AFFORDANCE_ERROR = "missing_step", "wrong_order", "affordance"
HALLUCINATION_ERROR, GOAL_UNMET = "hallucination", "goal_unmet"


@dataclass(frozen=True)
class ExecutionEvent:
    """An unresolved problem for the replanner. `error` is the world's error kind where there is one."""

    kind: str
    subtask_index: int
    step: str
    message: str
    observation: Observation
    error: str = ""
    action: str = ""


@dataclass(frozen=True)
class TraceEntry:
    """One executed low-level action; `recovery` marks actions the policy added (search, opening to look)."""

    subtask_index: int
    feedback: Feedback
    recovery: bool = False

    @property
    def action(self) -> Action:
        return self.feedback.action


@dataclass(frozen=True)
class SubtaskResult:
    index: int
    step: Step
    ok: bool
    actions: tuple[TraceEntry, ...]
    event: ExecutionEvent | None = None
    bound: dict[str, str] = field(default_factory=dict)  # type -> the instance the subtask used
    notes: tuple[str, ...] = ()  # what the policy recovered from


@dataclass(frozen=True)
class ExecutionResult:
    success: bool  # every subtask ran and (when a task was given) its goal holds at instance level
    steps_done: int
    low_level_trace: tuple[TraceEntry, ...]
    events: tuple[ExecutionEvent, ...]
    subtasks: tuple[SubtaskResult, ...]
    goal: GoalReport | None = None
    nav_cost: int = 0
    n_actions: int = 0
    failure: str = ""  # "" on success, else a category: missing_step, wrong_order, affordance, ... (diagnose)
    unmet: tuple[str, ...] = ()  # the failing subtask's domain preconditions unmet at that point of the plan


class _Abort(Exception):
    def __init__(self, kind: str, message: str, error: str = "", action: str = "") -> None:
        super().__init__(message)
        self.kind, self.message, self.error, self.action = kind, message, error, action


class Executor:
    """Runs subtasks in one world. Keeps memory across subtasks of a plan (unless `memory=False`)."""

    def __init__(self, world: AlfredWorld, domain: Domain | None = None, *, memory: bool = True,
                 step_budget: int = 600, max_search: int = 60, target: str = "alfred",
                 search_closed: bool = True) -> None:
        if domain is None:
            from graphthink.domain import load_domain

            domain = load_domain()
        self.world, self.domain, self.memory = world, domain, memory
        self.step_budget, self.max_search = step_budget, max_search
        self.search_closed = search_closed  # False: the search only looks, it does not open closed containers
        self.table = domain.translations[target]
        self.trace: list[TraceEntry] = []
        self.events: list[ExecutionEvent] = []
        self.related: set[str] = set()  # task-related types whose sightings are cached
        self.seen: dict[str, dict[str, int]] = {}  # type -> {instance: location} (memory)
        self.final_put: dict[str, str] = {}  # object type -> receptacle type of its last PutObject in the plan
        self.placed: set[str] = set()  # instances a PutObject of this plan put down (memory)
        self.touched: dict[str, str] = {}  # type -> last instance interacted with (memory)
        self.used_receptacle: dict[str, str] = {}  # receptacle type -> instance this plan put things in (memory)
        self.looked: dict[str, set[int]] = {}  # type -> locations fully inspected for it (memory)
        self._index = 0
        self._calls = 0
        self._notes: list[str] = []
        # Without memory the agent cannot tell instances apart: it takes one of those in view at random (seeded).
        self._rng = random.Random(zlib.crc32(f"{world.name}|{world.seed}|policy".encode()))

    # ------------------------------------------------------------------ public
    def relate(self, steps: Sequence[Step], whole_plan: bool = True) -> None:
        """Declare the task-related types (the plan's arguments and their slices) whose sightings are cached,
        and where the plan finally puts each type (objects put there count as placed, see `placed`)."""
        if whole_plan:
            self.final_put = {s.args[0]: s.args[1] for s in steps if s.action in (PUT_SUBTASK, PUTPICK_SUBTASK)
                              and len(s.args) == 2}
        sliceable = self.world.cls.sliceable
        for s in steps:
            for a in s.args:
                self.related.add(a)
                if a in sliceable:
                    self.related.add(a + "Sliced")

    def run_plan(self, steps: Sequence[Step], task: TaskType | None = None, args: Mapping[str, str] | None = None,
                 stop_on_error: bool = True) -> ExecutionResult:
        self.relate(steps)
        results = []
        for i, step in enumerate(steps):
            r = self.run_subtask(step, i)
            results.append(r)
            if not r.ok and stop_on_error:
                break
        goal = self.world.check_goal(task, args or {}) if task is not None else None
        done = sum(r.ok for r in results)
        ok = done == len(steps) and (goal is None or goal.success)
        failure, missing = "", ()
        bad = next((r for r in results if not r.ok), None)
        if bad is not None and bad.event is not None:
            failure, missing = diagnose(self.domain, self.world, steps, bad.index, bad.event)
        elif not ok:
            failure = GOAL_UNMET
        return ExecutionResult(ok, done, tuple(self.trace), tuple(self.events), tuple(results), goal,
                               sum(t.feedback.cost for t in self.trace if t.action.name == GOTO), len(self.trace),
                               failure, missing)

    def run_subtask(self, step: Step, index: int | None = None) -> SubtaskResult:
        """Expand and execute one subtask; on failure the event is also appended to `self.events`."""
        self._index = self._calls if index is None else index
        self._calls += 1
        self.relate([step], whole_plan=False)
        start = len(self.trace)
        self._notes = []
        ctx: dict[str, str] = {}
        try:
            bound = bind(self.domain, step)
            binding = bound.binding
            if binding is None:
                raise _Abort(BAD_STEP, bound.message, INVALID)
            tr = self.table.get(step.action)
            if tr is None:
                raise _Abort(BAD_STEP, f"no low-level translation for {step.action}", INVALID)
            held = self.world.held
            if held is not None:
                ctx[self.world.type_of(held)] = held
            values = dict(binding.values)
            low = [(a.action, tuple(t.ground(values) for t in a.args)) for a in tr.steps]
            for k, (name, targs) in enumerate(low):
                nxt = low[k + 1] if k + 1 < len(low) else None
                self._do(name, targs, ctx, binding, nxt)
            self._check_effects(binding, ctx)
        except _Abort as ab:
            ev = ExecutionEvent(ab.kind, self._index, step.text(), ab.message, self.world.observe(), ab.error,
                                ab.action)
            self.events.append(ev)
            return SubtaskResult(self._index, step, False, tuple(self.trace[start:]), ev, dict(ctx),
                                 tuple(self._notes))
        return SubtaskResult(self._index, step, True, tuple(self.trace[start:]), None, dict(ctx), tuple(self._notes))

    # ------------------------------------------------------------------ acting
    def _act(self, action: Action, recovery: bool = False, must: bool = True) -> Feedback:
        if len(self.trace) >= self.step_budget:
            raise _Abort(BUDGET, f"step budget of {self.step_budget} low-level actions exhausted", "",
                         action.text())
        fb = self.world.step(action)
        self.trace.append(TraceEntry(self._index, fb, recovery))
        if fb.ok:
            self._after(fb)
        elif must:
            raise _Abort(LOW_LEVEL_ERROR, fb.message, fb.error, action.text())
        return fb

    def _after(self, fb: Feedback) -> None:
        if not self.memory:
            return
        for kind, iid in fb.changes:
            if kind == "sliced":
                self.seen.get(self.world.type_of(iid), {}).pop(iid, None)
        self._cache(self.world.observe())

    def _cache(self, obs: Observation) -> None:
        for s in obs.objects:
            if s.type in self.related:
                self.seen.setdefault(s.type, {})[s.id] = obs.location
        if obs.holding is not None:
            self.seen.get(self.world.type_of(obs.holding), {}).pop(obs.holding, None)

    def _do(self, name: str, args: tuple[str, ...], ctx: dict[str, str], binding: Binding,
            nxt: tuple[str, tuple[str, ...]] | None) -> None:
        w = self.world
        main = binding.subtask.name == name  # the subtask's own action (OpenObject subtask -> OpenObject)
        if name == GOTO:
            target = args[0]
            acquire = nxt is not None and nxt[0] == PICKUP and nxt[1][0] == target
            # an OpenObject subtask (not, e.g., HeatObject's door): pick an instance that is still closed
            opening = binding.subtask.name == OPEN and nxt is not None and nxt[0] == OPEN and nxt[1][0] == target
            ctx[target] = self._goto(target, acquire, ctx, opening)
            return
        if name == PICKUP:
            t = args[0]
            iid = ctx.get(t)
            if iid is not None:
                self._open_around(iid)
            if iid is None or not w.is_visible(iid):
                iid = self._visible(t) or iid or t
            self._act(Action(PICKUP, iid))
            ctx[t] = w.held or iid
            self._record(w.held)
            self.placed.discard(w.held or "")  # in hand again: no longer where the plan put it
            return
        if name == PUT:
            o, r = args
            held = w.held
            oid = held if held is not None and w.type_of(held) == o else o
            rid = ctx.get(r) or self._here(r) or r
            if rid in w.receptacles and w.receptacles[rid].openable and rid not in w.opened and w.is_visible(rid):
                self._note(f"opened {rid} to put {oid} in it")
                self._act(Action(OPEN, rid), recovery=True)
            self._act(Action(PUT, oid, rid))
            if self.memory:
                if self.final_put.get(w.type_of(oid), w.type_of(rid)) == w.type_of(rid):
                    self.placed.add(oid)  # where the plan finally wants it: later pickups take another one
                self._record(oid)
                if rid in w.receptacles:
                    self.used_receptacle[w.type_of(rid)] = rid
            return
        t = args[0]
        iid = ctx.get(t) or self._here(t) or t
        if name in (OPEN, CLOSE) and not main and iid in w.receptacles and w.receptacles[iid].openable \
                and (iid in w.opened) == (name == OPEN):
            self._note(f"{iid} already {'open' if name == OPEN else 'closed'}: skipped {name}")
            return
        self._act(Action(name, iid))
        self._record(iid if iid in w.objects else None)

    def _record(self, iid: str | None) -> None:
        if self.memory and iid is not None and iid in self.world.objects:
            self.touched[self.world.type_of(iid)] = iid

    def _note(self, text: str) -> None:
        self._notes.append(text)

    def _here(self, t: str) -> str | None:
        """An instance of type t at the agent's location (receptacle, device or visible object)."""
        w = self.world
        for rid in w.receptacles_at(w.location):
            if w.type_of(rid) == t:
                return rid
        for did, d in w.devices.items():
            if d.type == t and d.location == w.location:
                return did
        return self._visible(t)

    def _visible(self, t: str, exclude: set[str] | frozenset[str] = frozenset()) -> str | None:
        cands = [s.id for s in self.world.observe().objects if s.type == t and s.id not in exclude]
        if not cands:
            return None
        return cands[0] if self.memory or len(cands) == 1 else self._rng.choice(cands)

    def _open_around(self, iid: str) -> None:
        """Recovery: the object is in a closed container right here -> open it."""
        w = self.world
        if iid not in w.objects or w.is_visible(iid):
            return
        for anc in w.ancestors(iid):
            if anc in w.receptacles:
                r = w.receptacles[anc]
                if r.location == w.location and r.openable and anc not in w.opened:
                    self._note(f"opened {anc} to reach {iid}")
                    self._act(Action(OPEN, anc), recovery=True)
                return

    # ------------------------------------------------------------------ navigation and search
    def _goto(self, target: str, acquire: bool, ctx: dict[str, str], opening: bool = False) -> str:
        w = self.world
        kind = w.kind(target)
        if kind is None:
            raise _Abort(LOW_LEVEL_ERROR, f"there is no {target} in this scene", HALLUCINATION,
                         Action(GOTO, target).text())
        if kind in ("receptacle", "device"):
            iid = target if target in w.receptacles or target in w.devices else None
            closed = [i for i in w.instances(target) if i not in w.opened] if opening and iid is None else []
            if closed:  # an OpenObject(type) subtask: open one that is still closed, the nearest first
                iid = min(closed, key=lambda i: (w.distance(w.location, w.location_of(i) or 0), i))
            if iid is None and self.memory:
                iid = self.used_receptacle.get(target)
            if iid is None:
                iid = min(w.instances(target), key=lambda i: (w.distance(w.location, w.location_of(i) or 0), i))
            self._act(Action(GOTO, iid))
            return iid
        held = w.held
        if target in w.objects:  # an instance id (from perception, e.g. a replanner's revised step)
            if target == held or (self._usable(target) and self._reach(target)):
                return target
            raise _Abort(NOT_FOUND, f"{target} is not reachable", NOT_VISIBLE, Action(GOTO, target).text())
        if held is not None and w.type_of(held) == target and not acquire:
            return held
        if not acquire and target in ctx and ctx[target] in w.objects and not w.objects[ctx[target]].gone:
            iid = ctx[target]
            self._act(Action(GOTO, iid))
            return iid
        iid = self._find(target, acquire)
        if iid is None:
            raise _Abort(NOT_FOUND, f"searched every place a {target} can be: no usable {target} found", NOT_VISIBLE,
                         Action(GOTO, target).text())
        return iid

    def _find(self, t: str, acquire: bool) -> str | None:
        exclude = self.placed if (self.memory and acquire) else set()
        if self.memory:
            last = self.touched.get(t)
            # The instance this plan handled last (cleaned, heated, put down for a moment) unless it is placed.
            if last is not None and last not in exclude and self._usable(last) and self._reach(last):
                return last
            for iid in self._known(t, exclude):
                if self._reach(iid):
                    return iid
        found = self._explore(t, exclude)
        # Reuse an instance the plan already placed only after an exhaustive search; a search that may not
        # open containers leaves "not found" to the replanner (which can decide to look inside them).
        if found is None and exclude and self.search_closed:
            for iid in self._known(t, set()):
                if self._reach(iid):
                    self._note(f"no other {t} found: reusing {iid}")
                    return iid
        return found

    def _usable(self, iid: str) -> bool:
        o = self.world.objects.get(iid)
        return o is not None and not o.gone and iid != self.world.held

    def _known(self, t: str, exclude: set[str]) -> list[str]:
        w = self.world
        cands = [(w.distance(w.location, loc), i) for i, loc in self.seen.get(t, {}).items()
                 if i not in exclude and self._usable(i)]
        return [i for _, i in sorted(cands)]

    def _reach(self, iid: str) -> bool:
        """Go to a remembered instance and make sure it is reachable (open its container); forget it if not."""
        w = self.world
        if w.location_of(iid) != w.location or not w.is_visible(iid):
            self._act(Action(GOTO, iid))
        self._open_around(iid)
        if w.is_visible(iid) and any(s.id == iid for s in w.observe().objects):
            return True
        self.seen.get(w.type_of(iid), {}).pop(iid, None)
        return False

    def _explore(self, t: str, exclude: set[str] | frozenset[str]) -> str | None:
        """Visit receptacle locations that can hold t (nearest first), opening closed ones to look inside."""
        w = self.world
        cls = w.cls
        hosts = cls.hosts_of(t)
        hosts = hosts | {h for m in hosts if m in cls.movable for h in cls.hosts_of(m)}
        todo = {w.receptacles[r].location for r in w.receptacles if w.receptacles[r].type in hosts}
        if self.memory:
            todo -= self.looked.get(t, set())
        visited = 0
        while visited < self.max_search:
            loc = w.location if w.location in todo else min(
                todo, key=lambda lc: (w.distance(w.location, lc), lc), default=None)
            if loc is None:
                return None
            todo.discard(loc)
            visited += 1
            if loc != w.location:
                rid = w.receptacles_at(loc)[0]
                self._note(f"searching for {t}: went to {rid}")
                self._act(Action(GOTO, rid), recovery=True)
            found = self._visible(t, exclude)
            if found is not None:
                return found
            for rid in w.receptacles_at(loc) if self.search_closed else ():
                r = w.receptacles[rid]
                if r.openable and rid not in w.opened and r.type in hosts:
                    self._note(f"opened {rid} to look for {t}")
                    self._act(Action(OPEN, rid), recovery=True)
                    found = self._visible(t, exclude)
                    if found is not None:
                        return found
                    self._act(Action(CLOSE, rid), recovery=True)
            if self.memory:
                self.looked.setdefault(t, set()).add(loc)
        return None

    # ------------------------------------------------------------------ effects
    def _check_effects(self, binding: Binding, ctx: dict[str, str]) -> None:
        w = self.world
        for lit in binding.subtask.post:
            if not lit.positive or lit.predicate not in _CHECKED_EFFECTS or not lit.args:
                continue
            t = lit.args[0].ground(binding.values)
            iid = ctx.get(t)
            if iid is None:
                continue
            st = w.state(iid)
            key = "on" if lit.predicate == "is_on" else lit.predicate
            if not st[key]:
                raise _Abort(EFFECT_MISSING, f"{iid} is not {lit.predicate.replace('is_', '')} after "
                             f"{binding.subtask.name}: a {w.type_of(iid)} cannot be made {key}", AFFORDANCE)


def diagnose(domain: Domain, world: AlfredWorld, steps: Sequence[Step], index: int, event: ExecutionEvent
             ) -> tuple[str, tuple[str, ...]]:
    """The failure category of a plan whose subtask `index` raised `event`, and the domain preconditions of that
    subtask unmet after steps[:index] (type level). A precondition failure is a wrong order when later steps
    establish an unmet precondition that names an object (holding(Apple)) at least as often as the rest of the
    plan uses it up (so the plan has the steps, in the wrong order), else a missing step."""
    if event.error == AFFORDANCE or event.kind == EFFECT_MISSING:
        return AFFORDANCE_ERROR, ()
    if event.error == HALLUCINATION:
        return HALLUCINATION_ERROR, ()
    if event.kind in (NOT_FOUND, BUDGET, BAD_STEP):
        return event.kind, ()
    trace = simulate(domain, world.env_objects(domain), steps)
    b = trace.steps[index].bound.binding
    if b is None:
        return BAD_STEP, ()
    missing = trace.steps[index].unmet
    texts = tuple(("" if lit.positive else "not ") + f"{g[0]}({', '.join(g[1:])})" if len(g) > 1 else g[0]
                  for lit in missing for g in [lit.ground(b.values)])
    grounded = {lit.ground(b.values) for lit in missing if lit.args and lit.positive}
    made: dict[tuple[str, ...], int] = {}
    used: dict[tuple[str, ...], int] = {}
    for k, later in enumerate(trace.steps[index:]):
        lb = later.bound.binding
        if lb is None:
            continue
        for p in lb.subtask.post:
            atom = p.ground(lb.values)
            if atom in grounded:
                if p.positive and k > 0:
                    made[atom] = made.get(atom, 0) + 1
                elif not p.positive:
                    used[atom] = used.get(atom, 0) + 1
    if any(made.get(a, 0) >= max(1, used.get(a, 0)) for a in grounded):
        return WRONG_ORDER, texts
    return MISSING_STEP, texts
