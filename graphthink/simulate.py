"""The one type-level plan simulator: every check of a plan is a reading of its `Trace`.

    trace = simulate(domain, env_objects, steps, goal)      # per-step state, status, first failure, goal check
    trace.status                                            # TraceStatus.VALID | INVALID_STEP | GOAL_UNMET
    trace.first_failure, trace.failed_literal               # the first step that cannot run and why

    sim = Simulator(domain, env_objects)                    # incremental, for the decoder
    cur = sim.start()
    cur, result = sim.step(cur, Step("PickupObject", ("Apple",)))
    sim.executable(cur)                                     # ground steps that can run next (node, edge, state)

A step runs when it binds (known subtask, right arity), its arguments are scene objects of its parameters'
meta-classes, and its preconditions hold. The edge check (the first step a start subtask, every transition an
edge of the task graph) is recorded per step but does not stop the state: the graph and the state are two
readings. A step that cannot run still progresses the state (its effects apply), so one error does not hide the
next; with `repair=True` its unmet preconditions are first assumed (counted once, as the fidelity metrics want).
Effects apply through `semantics.apply`: deletes first, then adds; a positive literal adds one count to its
atom, a negative one clears it, and a wildcard negative one (`not in(o, _)`) takes one instance of `o` out (see
graphthink.semantics). A counted goal literal (`in(o, r) * 2`) says the scene has that many `o`s: `simulate`
with a goal adds their `exists(o)` atoms to the initial state (`semantics.instance_atoms`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from enum import Enum
from functools import cached_property
from itertools import product

from graphthink.plan import Step
from graphthink.semantics import (
    Atom,
    BindResult,
    BindStatus,
    EnvObjects,
    State,
    apply,
    bind,
    class_members,
    initial_state,
    instance_atoms,
    unmet,
)
from gtdomain.ir import Domain, Literal


class StepStatus(str, Enum):
    """Why a step can or cannot run, in the order the checks are made."""

    OK = "ok"
    UNKNOWN_SUBTASK = "unknown_subtask"
    ARITY = "arity"
    ABSENT_OBJECT = "absent_object"  # an argument is not a scene object of its parameter's meta-classes
    UNMET_PRECONDITION = "unmet_precondition"


class TraceStatus(str, Enum):
    """The plan as a whole (as unified-planning's ValidationResultStatus, with the failure kind)."""

    VALID = "valid"  # every step runs and the goal (if any) holds at the end
    INVALID_STEP = "invalid_step"
    GOAL_UNMET = "goal_unmet"


@dataclass(frozen=True)
class GoalAtom:
    """A ground goal literal: `atom` holds at least `count` times (or, negated, not at all)."""

    atom: Atom
    count: int = 1
    positive: bool = True

    def text(self) -> str:
        core = f"{self.atom[0]}({', '.join(self.atom[1:])})" if len(self.atom) > 1 else self.atom[0]
        return ("" if self.positive else "not ") + core + (f" * {self.count}" if self.count > 1 else "")

    @property
    def units(self) -> int:
        """What the goal-condition rate counts: `count` for a positive atom, 1 for a negative one."""
        return self.count if self.positive else 1

    def achieved(self, counts: Mapping[Atom, int]) -> int:
        """Goal units that hold given the atom counts of a state."""
        have = counts.get(self.atom, 0)
        return min(have, self.count) if self.positive else int(have == 0)

    def to_json(self) -> dict:
        return {"predicate": self.atom[0], "args": list(self.atom[1:]), "count": self.count,
                "positive": self.positive}

    @classmethod
    def from_json(cls, d: Mapping) -> GoalAtom:
        return cls((d["predicate"], *d["args"]), int(d.get("count", 1)), bool(d.get("positive", True)))


def ground_goal(lits: Iterable[Literal], values: Mapping[str, str]) -> tuple[GoalAtom, ...]:
    return tuple(GoalAtom(lit.ground(dict(values)), lit.count, lit.positive) for lit in lits)


def task_goal(domain: Domain, task_name: str, task_args: Mapping[str, str]) -> tuple[GoalAtom, ...]:
    """The goal of a task type bound to `task_args` (parameters left out take their defaults)."""
    task = domain.task_by_name[task_name]
    return ground_goal(task.goal, {p.name: task_args.get(p.name, p.default or "") for p in task.params})


@dataclass(frozen=True)
class GoalCheck:
    goal: tuple[GoalAtom, ...]
    unmet: tuple[GoalAtom, ...]
    achieved: int  # goal units that hold (see GoalAtom.units)

    @property
    def holds(self) -> bool:
        return not self.unmet

    @property
    def units(self) -> int:
        return sum(g.units for g in self.goal)

    @property
    def gc(self) -> float:
        """Goal-condition rate: the fraction of goal units that hold (1.0 for an empty goal)."""
        return self.achieved / self.units if self.units else 1.0


def check_goal(goal: Sequence[GoalAtom], state: State) -> GoalCheck:
    counts = state.counts()
    return GoalCheck(tuple(goal), tuple(g for g in goal if g.achieved(counts) < g.units),
                     sum(g.achieved(counts) for g in goal))


@dataclass(frozen=True)
class StepResult:
    index: int  # 0-based position in the plan
    step: Step
    bound: BindResult
    status: StepStatus
    absent: tuple[str, ...]  # parameters whose value is not a scene object of their meta-classes
    unmet: tuple[Literal, ...]  # preconditions that do not hold before the step (bound steps only)
    edge: bool | None  # a start subtask / an edge from the previous step; None: the previous step is unknown
    before: State
    after: State

    @property
    def ok(self) -> bool:
        return self.status is StepStatus.OK


@dataclass(frozen=True)
class Trace:
    """A simulated plan: one StepResult per step, the states between them and the goal check."""

    steps: tuple[StepResult, ...]
    initial: State
    goal: GoalCheck | None = None

    @property
    def final(self) -> State:
        return self.steps[-1].after if self.steps else self.initial

    @property
    def first_failure(self) -> StepResult | None:
        """The first step that cannot run (None: every step runs)."""
        return next((r for r in self.steps if not r.ok), None)

    @property
    def failed_literal(self) -> Literal | None:
        """The first unmet precondition of the first failing step, if that is why it fails."""
        bad = self.first_failure
        return bad.unmet[0] if bad is not None and bad.status is StepStatus.UNMET_PRECONDITION else None

    @property
    def executable(self) -> bool:
        return all(r.ok for r in self.steps)

    @property
    def graph_ok(self) -> bool:
        """The paper's graph verification V_node * V_edge: a non-empty plan of bound steps over scene objects,
        starting with a start subtask, every transition an edge of the task graph."""
        return bool(self.steps) and all(r.bound.ok and not r.absent and r.edge for r in self.steps)

    @property
    def status(self) -> TraceStatus:
        if not self.executable:
            return TraceStatus.INVALID_STEP
        return TraceStatus.GOAL_UNMET if self.goal is not None and not self.goal.holds else TraceStatus.VALID

    @property
    def success(self) -> bool:
        return self.status is TraceStatus.VALID


@dataclass(frozen=True)
class Cursor:
    """A position in a simulated plan: the state, the previous subtask (None: none or unknown) and the index."""

    state: State
    prev: str | None = None
    index: int = 0


@dataclass(frozen=True)
class _Ground:
    step: Step
    pre: tuple[tuple[Atom, int, bool], ...]  # (atom, count, positive)


class Simulator:
    """The simulator over one scene; `step` advances a Cursor by one step (no replay from the start)."""

    def __init__(self, domain: Domain, env_objects: EnvObjects, extra: Iterable[Atom] = ()) -> None:
        self.domain = domain
        self.env_objects = {c: tuple(v) for c, v in env_objects.items()}
        self.initial = initial_state(domain, self.env_objects, extra)
        self._members: dict[tuple[str, ...], tuple[str, ...]] = {}

    def start(self) -> Cursor:
        return Cursor(self.initial)

    def members(self, classes: Sequence[str]) -> tuple[str, ...]:
        """Scene objects of any of `classes` (`semantics.class_members`: listed under one of them, or a domain
        member of one of them listed under any class), sorted."""
        key = tuple(classes)
        if key not in self._members:
            self._members[key] = tuple(sorted(class_members(self.domain, self.env_objects, key)))
        return self._members[key]

    def step(self, cursor: Cursor, step: Step, repair: bool = False) -> tuple[Cursor, StepResult]:
        d = self.domain
        bound = bind(d, step)
        known = step.action in d.subtask_by_name
        if cursor.index == 0:
            edge: bool | None = step.action in d.start_subtasks
        else:
            edge = None if cursor.prev is None else step.action in d.successors.get(cursor.prev, ())
        b = bound.binding
        if b is None:
            status = StepStatus.UNKNOWN_SUBTASK if bound.status is BindStatus.UNKNOWN_SUBTASK else StepStatus.ARITY
            result = StepResult(cursor.index, step, bound, status, (), (), edge, cursor.state, cursor.state)
            return Cursor(cursor.state, step.action if known else None, cursor.index + 1), result
        absent = tuple(p.name for p in b.subtask.params if b.values[p.name] not in self.members(p.classes))
        missing = tuple(unmet(cursor.state, b.subtask.pre, b.values))
        state = cursor.state
        if repair and missing:
            counts = state.counts()
            for lit in missing:
                counts[lit.ground(b.values)] = lit.count if lit.positive else 0
            state = State.of(counts)
        after = apply(state, b)
        status = (StepStatus.ABSENT_OBJECT if absent else StepStatus.UNMET_PRECONDITION if missing
                  else StepStatus.OK)
        result = StepResult(cursor.index, step, bound, status, absent, missing, edge, cursor.state, after)
        return Cursor(after, step.action, cursor.index + 1), result

    def run(self, steps: Sequence[Step], goal: Sequence[GoalAtom] | None = None, repair: bool = False) -> Trace:
        cursor, results = self.start(), []
        for s in steps:
            cursor, r = self.step(cursor, s, repair)
            results.append(r)
        return Trace(tuple(results), self.initial, None if goal is None else check_goal(goal, cursor.state))

    def advance(self, steps: Sequence[Step], cursor: Cursor | None = None) -> Cursor:
        """The cursor after `steps` (from `cursor`, default the start)."""
        cursor = cursor or self.start()
        for s in steps:
            cursor, _ = self.step(cursor, s)
        return cursor

    @cached_property
    def _ground(self) -> dict[str, tuple[_Ground, ...]]:
        """Every subtask over the scene's objects (defaults written out), with its ground preconditions."""
        out = {}
        for sub in self.domain.subtasks:
            rows = []
            for args in product(*(self.members(p.classes) for p in sub.params)):
                values = {p.name: a for p, a in zip(sub.params, args, strict=True)}
                pre = tuple((lit.ground(values), lit.count, lit.positive) for lit in sub.pre)
                rows.append(_Ground(Step(sub.name, tuple(args)), pre))
            out[sub.name] = tuple(rows)
        return out

    def allowed_subtasks(self, cursor: Cursor) -> tuple[str, ...]:
        """Subtasks the task graph allows next (all of them after an unknown step)."""
        d = self.domain
        if cursor.index == 0:
            return d.start_subtasks
        return tuple(s.name for s in d.subtasks) if cursor.prev is None else d.successors.get(cursor.prev, ())

    def executable(self, cursor: Cursor) -> tuple[Step, ...]:
        """Ground steps over the scene's objects that pass the node, edge and state checks at `cursor`."""
        counts = cursor.state.counts()
        return tuple(g.step for name in self.allowed_subtasks(cursor) for g in self._ground.get(name, ())
                     if all((counts.get(a, 0) >= c) if pos else not counts.get(a, 0) for a, c, pos in g.pre))

    def executable_names(self, cursor: Cursor) -> frozenset[str]:
        """Subtask names with at least one executable ground step at `cursor`."""
        return frozenset(s.action for s in self.executable(cursor))


def goal_instances(goal: Sequence[GoalAtom] | None, extra: Iterable[Atom] = ()) -> list[Atom]:
    """The `exists(o)` atoms a goal's counted literals imply (`semantics.instance_atoms`), less those in `extra`."""
    have = set(extra)
    return [a for a in instance_atoms((g.atom, g.count, g.positive) for g in goal or ()) if a not in have]


def simulate(domain: Domain, env_objects: EnvObjects, steps: Sequence[Step], goal: Sequence[GoalAtom] | None = None,
             *, extra: Iterable[Atom] = (), repair: bool = False) -> Trace:
    """Simulate `steps` from the scene's initial state (plus `extra` atoms and the goal's instances, see
    `goal_instances`); check `goal` at the end."""
    extra = tuple(extra)
    return Simulator(domain, env_objects, (*goal_instances(goal, extra), *extra)).run(steps, goal, repair)


def next_steps(domain: Domain, env_objects: EnvObjects, prefix: Sequence[Step],
               extra: Iterable[Atom] = ()) -> tuple[Step, ...]:
    """Ground steps executable after `prefix` (one-off; a decoder keeps a Simulator and steps its Cursor)."""
    sim = Simulator(domain, env_objects, extra)
    return sim.executable(sim.advance(prefix))
