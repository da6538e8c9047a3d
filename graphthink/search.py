"""Task-graph search: shortest graph-valid plans from the domain's preconditions and effects.

Steps are grounded on the scene's object types (per meta-class, defaults written out); a step may follow the
previous one only along an edge of the task graph (`domain.edge_set`). The search runs over grounded states
projected onto the atoms relevant to the goal (backward relevance), so choices that cannot matter (where to
put the knife down) collapse into one state and the first choice in a fixed object order wins.

- `shortest_plan`: breadth-first search, the lexicographically first shortest plan (deterministic GT plans).
- `beam_plan`: stepwise greedy/beam expansion guided by the additive relaxed-plan heuristic: the paper's
  Appendix C task-graph search baseline, myopic by construction.
"""

from __future__ import annotations

import heapq
import itertools
from collections import deque
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

from graphthink.plan import Step
from graphthink.semantics import WILDCARD, EnvObjects, class_members, initial_state, instance_atoms, take_out
from graphthink.simulate import GoalAtom
from gtdomain.ir import Domain, Subtask

Atom = tuple[str, ...]
UNREACHABLE = 10**6
StepFilter = Callable[[Step], bool]


@dataclass(frozen=True)
class GroundStep:
    step: Step
    order: int
    pre_pos: tuple[tuple[Atom, int], ...]
    pre_neg: tuple[Atom, ...]
    add: tuple[Atom, ...]
    delete: tuple[Atom, ...]


def _candidates(domain: Domain, env_objects: EnvObjects, classes: Sequence[str], prefer: Sequence[str]) -> list[str]:
    names = class_members(domain, env_objects, classes)
    rank = {n: i for i, n in enumerate(prefer)}
    return sorted(names, key=lambda n: (rank.get(n, len(rank)), n))


def ground_steps(domain: Domain, env_objects: EnvObjects, allowed: StepFilter | None = None,
                 prefer: Sequence[str] = ()) -> list[GroundStep]:
    """Every step over the scene's objects (parameters range over their meta-classes' members present;
    without `allowed`, a parameter's default is its only value when the scene has it)."""
    out: list[GroundStep] = []
    for sub in domain.subtasks:
        pools = [_candidates(domain, env_objects, p.classes, prefer) for p in sub.params]
        if allowed is None:  # no affordance knowledge: a parameter with a default takes it where present
            pools = [[p.default] if p.default in pool else pool for p, pool in zip(sub.params, pools, strict=True)]
        for args in itertools.product(*pools):
            step = Step(sub.name, tuple(args))
            if allowed is not None and not allowed(step):
                continue
            out.append(_ground(sub, step, len(out)))
    return out


def _ground(sub: Subtask, step: Step, order: int) -> GroundStep:
    values = {p.name: a for p, a in zip(sub.params, step.args, strict=True)}
    pre_pos = tuple((lit.ground(values), lit.count) for lit in sub.pre if lit.positive)
    pre_neg = tuple(lit.ground(values) for lit in sub.pre if not lit.positive)
    add = tuple(lit.ground(values) for lit in sub.post if lit.positive)
    delete = tuple(lit.ground(values) for lit in sub.post if not lit.positive)
    return GroundStep(step, order, pre_pos, pre_neg, add, delete)


def relevant(steps: Sequence[GroundStep], goal: Sequence[GoalAtom]) -> tuple[list[GroundStep], frozenset[Atom]]:
    """Backward relevance: steps that add (or delete) an atom the goal or a relevant step's precondition needs."""
    want_pos = {g.atom for g in goal if g.positive}
    want_neg = {g.atom for g in goal if not g.positive}
    chosen: set[int] = set()
    changed = True
    while changed:
        changed = False
        for i, s in enumerate(steps):
            if i in chosen or not (want_pos.intersection(s.add) or want_neg.intersection(s.delete)):
                continue
            chosen.add(i)
            changed = True
            want_pos.update(a for a, _ in s.pre_pos)
            want_neg.update(s.pre_neg)
    atoms = frozenset(want_pos | want_neg)
    rel, kinds = [], set()
    for i, s in enumerate(steps):  # steps alike on the relevant atoms are one choice: keep the first
        kind = (s.step.action, s.pre_pos, s.pre_neg, tuple(a for a in s.add if a in atoms),
                tuple(a for a in s.delete if a in atoms))
        if i in chosen and kind not in kinds:
            kinds.add(kind)
            rel.append(s)
    # Bridges: steps with no relevant effect that only move along the graph; one per subtask suffices.
    seen = {s.step.action for s in rel}
    for s in steps:
        if s.step.action not in seen and all(a in atoms for a, _ in s.pre_pos) and all(a in atoms for a in s.pre_neg):
            rel.append(s)
            seen.add(s.step.action)
    rel.sort(key=lambda s: s.order)
    return rel, atoms


State = tuple[tuple[tuple[Atom, int], ...], str]  # projected atom counts, previous subtask ("" at the start)


@dataclass(frozen=True, eq=False)
class SearchProblem:
    domain: Domain
    steps: tuple[GroundStep, ...]
    atoms: frozenset[Atom]
    goal: tuple[GoalAtom, ...]
    caps: dict[Atom, int]
    start: State

    def applicable(self, state: State) -> list[GroundStep]:
        counts = dict(state[0])
        succ = set(self.domain.successors.get(state[1], ()) if state[1] else self.domain.start_subtasks)
        return [s for s in self.steps
                if s.step.action in succ
                and all(counts.get(a, 0) >= c for a, c in s.pre_pos)
                and not any(counts.get(a, 0) for a in s.pre_neg)]

    def apply(self, state: State, s: GroundStep) -> State:
        counts = dict(state[0])
        for a in s.delete:
            if WILDCARD in a[1:]:
                take_out(counts, a)
            else:
                counts.pop(a, None)
        for a in s.add:
            if a in self.atoms:
                counts[a] = min(counts.get(a, 0) + 1, self.caps.get(a, 1))
        return tuple(sorted((a, c) for a, c in counts.items() if c > 0)), s.step.action

    @cached_property
    def achievers(self) -> dict[Atom, tuple[GroundStep, ...]]:
        out: dict[Atom, list[GroundStep]] = {}
        for s in self.steps:
            for a in s.add:
                out.setdefault(a, []).append(s)
        return {a: tuple(v) for a, v in out.items()}

    @cached_property
    def consumers(self) -> dict[Atom, tuple[GroundStep, ...]]:
        """Steps by positive precondition (each distinct precondition atom once)."""
        out: dict[Atom, list[GroundStep]] = {}
        for s in self.steps:
            for a, _ in s.pre_pos:
                out.setdefault(a, []).append(s)
        return {a: tuple(v) for a, v in out.items()}

    @cached_property
    def free_steps(self) -> tuple[GroundStep, ...]:
        return tuple(s for s in self.steps if not s.pre_pos)

    @cached_property
    def goal_k(self) -> int:
        """The most goal atoms one step adds at once."""
        return max([1] + [sum(1 for g in self.goal if g.positive and g.atom in s.add) for s in self.steps])

    def lower_bound(self, state: State) -> int:
        """Admissible: steps adding unmet goal atoms, plus steps adding landmarks (atoms every achiever of a
        pending atom needs, false now) whose achievers add no unmet goal atom (so they are other steps)."""
        counts = dict(state[0])
        pending = {g.atom for g in self.goal if g.positive and counts.get(g.atom, 0) < g.count}
        units = self.unmet(state)
        marks: set[Atom] = set()
        queue = list(pending)
        while queue:
            atom = queue.pop()
            ach = self.achievers.get(atom, ())
            if not ach:
                return UNREACHABLE  # nothing can add it any more
            need = set.intersection(*({a for a, _ in s.pre_pos} for s in ach))
            for p in need:
                if p not in marks and p not in pending and counts.get(p, 0) == 0:
                    marks.add(p)
                    queue.append(p)
        own = [p for p in marks if not any(pending.intersection(s.add) for s in self.achievers.get(p, ()))]
        k = max([1] + [len(set(s.add).intersection(own)) for p in own for s in self.achievers.get(p, ())])
        return -(-units // self.goal_k) + -(-len(own) // k)

    def unmet(self, state: State) -> int:
        """Goal units that do not hold (GoalAtom.units - achieved)."""
        counts = dict(state[0])
        return sum(g.units - g.achieved(counts) for g in self.goal)


def make_problem(domain: Domain, env_objects: EnvObjects, goal: Sequence[GoalAtom],
                 allowed: StepFilter | None = None, prefer: Sequence[str] = (),
                 init_extra: Iterable[Atom] = (), steps: Sequence[GroundStep] | None = None) -> SearchProblem:
    """The search problem of reaching `goal` from the scene's initial state; `steps` (already grounded, e.g.
    cached per scene) replace grounding over `env_objects`, and `allowed` filters them."""
    if steps is None:
        steps = ground_steps(domain, env_objects, allowed, prefer)
    elif allowed is not None:
        steps = [s for s in steps if allowed(s.step)]
    steps, atoms = relevant(steps, goal)
    caps = {g.atom: g.count for g in goal if g.positive}
    instances = instance_atoms((g.atom, g.count, g.positive) for g in goal)
    for a in instances:
        caps[a] = caps.get(a, 1) + 1
    init = initial_state(domain, env_objects, (*init_extra, *instances)).counts()
    start = tuple(sorted((a, min(c, caps.get(a, 1))) for a, c in init.items() if a in atoms)), ""
    return SearchProblem(domain, tuple(steps), atoms, tuple(goal), caps, start)


@dataclass(frozen=True)
class SearchResult:
    plan: tuple[Step, ...] | None
    expanded: int
    partial: tuple[Step, ...] = ()  # beam search that fails: the best partial plan it reached

    @property
    def found(self) -> bool:
        return self.plan is not None


def shortest_plan(problem: SearchProblem, max_depth: int = 20, max_expanded: int = 200_000) -> SearchResult:
    """Breadth-first search: the first shortest graph-valid plan in the fixed step order, or None."""
    start = problem.start
    if problem.unmet(start) == 0:
        return SearchResult((), 0)
    parent: dict[State, tuple[State, GroundStep] | None] = {start: None}
    frontier = deque([(start, 0)])
    expanded = 0
    while frontier:
        state, depth = frontier.popleft()
        if depth >= max_depth or expanded >= max_expanded:
            continue
        expanded += 1
        for s in problem.applicable(state):
            nxt = problem.apply(state, s)
            if nxt in parent:
                continue
            parent[nxt] = (state, s)
            if problem.unmet(nxt) == 0:
                return SearchResult(_trace(parent, nxt), expanded)
            frontier.append((nxt, depth + 1))
    return SearchResult(None, expanded)


def astar_plan(problem: SearchProblem, max_depth: int = 20, max_expanded: int = 100_000) -> SearchResult:
    """A* with an admissible landmark heuristic (`SearchProblem.lower_bound`): a shortest graph-valid plan;
    ties broken first-in-first-out, i.e. by the fixed step order."""
    start = problem.start
    parent: dict[State, tuple[State, GroundStep] | None] = {start: None}
    best_g = {start: 0}
    counter = itertools.count()
    h0 = problem.lower_bound(start)
    if h0 > max_depth:
        return SearchResult(None, 0)
    heap = [(h0, next(counter), 0, start)]
    expanded = 0
    while heap:
        _, _, g, state = heapq.heappop(heap)
        if g > best_g.get(state, g):
            continue
        if problem.unmet(state) == 0:
            return SearchResult(_trace(parent, state), expanded)
        if g >= max_depth or expanded >= max_expanded:
            continue
        expanded += 1
        for s in problem.applicable(state):
            nxt = problem.apply(state, s)
            if g + 1 >= best_g.get(nxt, max_depth + 1):
                continue
            h = problem.lower_bound(nxt)
            if g + 1 + h > max_depth:
                continue
            best_g[nxt] = g + 1
            parent[nxt] = (state, s)
            heapq.heappush(heap, (g + 1 + h, next(counter), g + 1, nxt))
    return SearchResult(None, expanded)


def _trace(parent: Mapping[State, tuple[State, GroundStep] | None], state: State) -> tuple[Step, ...]:
    out = []
    link = parent[state]
    while link is not None:
        state, s = link
        out.append(s.step)
        link = parent[state]
    return tuple(reversed(out))


def h_add(problem: SearchProblem, state: State) -> float:
    """Additive relaxed-plan heuristic: sum over unmet goal units of their relaxed achievement costs
    (Dijkstra-style propagation: a step fires once all its positive preconditions have a cost)."""
    cost: dict[Atom, float] = {}
    heap: list[tuple[float, int, Atom]] = []
    tie = itertools.count()
    for a, _ in state[0]:
        cost[a] = 0.0
        heap.append((0.0, next(tie), a))
    waiting = {id(s): len(s.pre_pos) for s in problem.steps}
    total = {id(s): 0.0 for s in problem.steps}
    for s in problem.free_steps:
        for a in s.add:
            if a in problem.atoms and cost.get(a, float("inf")) > 1.0:
                cost[a] = 1.0
                heap.append((1.0, next(tie), a))
    heapq.heapify(heap)
    done: set[Atom] = set()
    while heap:
        c, _, atom = heapq.heappop(heap)
        if atom in done:
            continue
        done.add(atom)
        for s in problem.consumers.get(atom, ()):
            key = id(s)
            waiting[key] -= 1
            total[key] += c
            if waiting[key] == 0:
                sc = 1.0 + total[key]
                for a in s.add:
                    if a in problem.atoms and sc < cost.get(a, float("inf")):
                        cost[a] = sc
                        heapq.heappush(heap, (sc, next(tie), a))
    counts = dict(state[0])
    out = 0.0
    for g in problem.goal:
        if g.positive:
            missing = g.count - counts.get(g.atom, 0)
            if missing > 0:
                out += missing * max(cost.get(g.atom, float("inf")), 1.0)
        elif counts.get(g.atom, 0):
            out += 1.0
    return out


def beam_plan(problem: SearchProblem, width: int = 1, max_depth: int = 20) -> SearchResult:
    """Stepwise expansion: keep the `width` best partial plans by h_add after every step (width 1 = greedy).
    States are never revisited, so a myopic choice can strand it; then its last best partial plan is returned."""
    beam: list[tuple[State, tuple[Step, ...]]] = [(problem.start, ())]
    if problem.unmet(problem.start) == 0:
        return SearchResult((), 0)
    seen = {problem.start}
    expanded = 0
    for _ in range(max_depth):
        scored = []
        for state, plan in beam:
            expanded += 1
            for s in problem.applicable(state):
                nxt = problem.apply(state, s)
                if nxt in seen:
                    continue
                seen.add(nxt)
                if problem.unmet(nxt) == 0:
                    return SearchResult((*plan, s.step), expanded)
                idle = nxt[0] == state[0]  # a pure move along the graph: no progress, one step spent
                scored.append((h_add(problem, nxt) + idle, len(scored), nxt, (*plan, s.step)))
        scored = [t for t in scored if t[0] != float("inf")]
        if not scored:
            break
        scored.sort(key=lambda t: (t[0], t[1]))
        beam = [(st, pl) for _, _, st, pl in scored[:width]]
    return SearchResult(None, expanded, beam[0][1])


def reachable_atoms(domain: Domain, env_objects: EnvObjects, steps: Sequence[GroundStep]) -> frozenset[Atom]:
    """Atoms reachable from the initial state when effects never delete (a cheap feasibility filter)."""
    have = set(initial_state(domain, env_objects).counts())
    changed = True
    while changed:
        changed = False
        for s in steps:
            if all(a in have for a, _ in s.pre_pos) and not set(s.add) <= have:
                have.update(s.add)
                changed = True
    return frozenset(have)


def graph_valid(domain: Domain, plan: Sequence[Step]) -> bool:
    return all((a.action, b.action) in domain.edge_set for a, b in itertools.pairwise(plan))
