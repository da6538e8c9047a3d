"""Task-graph construction by transition compatibility (paper 3.1.1).

An edge p -> q exists when, under some binding of the two subtasks' parameters that the meta-classes
allow, the state after p (p's effects, plus p's preconditions that p does not change) establishes at
least one precondition of q and contradicts none. A subtask with no preconditions may follow any
subtask. `allow` lines then add edges and `forbid` lines remove them (forbid wins).

Candidate pairs come from an index of preconditions by (predicate, polarity, meta-class of the first
argument), so the work grows with the number of interacting pairs, not with all pairs.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from gtdomain.ir import Domain, Edge, EdgeOverride, Literal, Subtask, Term

TermKey = tuple[str, str]  # ("p"|"q", param name [+ suffix]) or ("c", constant)


@dataclass
class Universe:
    """Member sets of the meta-classes, and which meta-classes share members."""

    classes: dict[str, frozenset[str]]
    exclusive: dict[str, int] = field(default_factory=dict)
    member_classes: dict[str, frozenset[str]] = field(default_factory=dict)
    overlap: dict[str, frozenset[str]] = field(default_factory=dict)
    members: frozenset[str] = frozenset()

    @classmethod
    def build(cls, classes: dict[str, Iterable[str]], exclusive: Iterable[Iterable[str]] = ()) -> Universe:
        sets = {name: frozenset(members) for name, members in classes.items()}
        member_classes: dict[str, set[str]] = defaultdict(set)
        for name, members in sets.items():
            for m in members:
                member_classes[m].add(name)
        overlap: dict[str, set[str]] = {name: {name} for name in sets}
        for owners in member_classes.values():
            for c in owners:
                overlap[c] |= owners
        groups = {pred: i for i, group in enumerate(exclusive) for pred in group}
        return cls(sets, groups, {m: frozenset(v) for m, v in member_classes.items()},
                   {c: frozenset(v) for c, v in overlap.items()}, frozenset(member_classes))

    def domain(self, class_names: Sequence[str]) -> frozenset[str]:
        if len(class_names) == 1:
            return self.classes.get(class_names[0], frozenset())
        return frozenset().union(*(self.classes.get(c, frozenset()) for c in class_names))


def covers(effect: Literal, lit: Literal) -> bool:
    """Does `effect` speak of `lit`'s atom? A wildcard argument (`not in(o, _)`) stands for any value."""
    return (effect.predicate == lit.predicate and len(effect.args) == len(lit.args)
            and all(e.kind == "any" or e == a for e, a in zip(effect.args, lit.args, strict=True)))


def post_state(sub: Subtask) -> tuple[Literal, ...]:
    """p's effects plus the preconditions p leaves unchanged (the frame)."""
    carried = tuple(lit for lit in sub.pre if not any(covers(e, lit) for e in sub.post))
    return tuple(sub.post) + carried


class Unifier:
    """Union-find over terms of p, q and constants, each class with a domain of admissible members."""

    def __init__(self, domains: dict[TermKey, frozenset[str]]):
        self.parent: dict[TermKey, TermKey] = {}
        self.dom: dict[TermKey, frozenset[str]] = dict(domains)

    def copy(self) -> Unifier:
        other = Unifier(self.dom)
        other.parent = dict(self.parent)
        return other

    def find(self, k: TermKey) -> TermKey:
        while k in self.parent:
            k = self.parent[k]
        return k

    def union(self, a: TermKey, b: TermKey) -> bool:
        ra, rb = self.find(a), self.find(b)
        if ra == rb:
            return True
        if ra[0] == "c" and rb[0] == "c":
            return False
        merged = self.dom.get(ra, frozenset()) & self.dom.get(rb, frozenset())
        if not merged:
            return False
        if rb[0] == "c":
            ra, rb = rb, ra
        self.parent[rb] = ra
        self.dom[ra] = merged
        return True

    def same(self, a: TermKey, b: TermKey) -> bool:
        return self.find(a) == self.find(b)

    def binding(self, p: Subtask, q: Subtask) -> dict[str, str]:
        """Which parameters were identified: `source.x`/`target.y` -> a constant or the other side's name."""
        names = {"p": "source", "q": "target"}
        keys = [("p", prm.name) for prm in p.params] + [("q", prm.name) for prm in q.params]
        groups: dict[TermKey, list[TermKey]] = defaultdict(list)
        for k in set(keys) | set(self.parent):
            groups[self.find(k)].append(k)
        out = {}
        for k in keys:
            root = self.find(k)
            mates = sorted(m for m in groups[root] if m != k and m[0] in "pq")
            if root[0] == "c":
                out[f"{names[k[0]]}.{k[1]}"] = root[1]
            elif k[0] == "q" and any(m[0] == "p" for m in mates):
                out[f"{names[k[0]]}.{k[1]}"] = " = ".join(f"{names[m[0]]}.{m[1]}" for m in mates if m[0] == "p")
        return out


def _key(side: str, term: Term) -> TermKey:
    if term.kind == "const":
        return ("c", term.value + term.suffix)
    return (side, term.value + (f"+{term.suffix}" if term.suffix else ""))


def _domains(universe: Universe, p: Subtask, q: Subtask, lits: Iterable[Literal], consts: Iterable[Term]) -> dict:
    doms: dict[TermKey, frozenset[str]] = {}
    for side, sub in (("p", p), ("q", q)):
        for prm in sub.params:
            doms[(side, prm.name)] = universe.domain(prm.classes)
    everything = universe.members
    for side, sub in (("p", p), ("q", q)):
        classes = {prm.name: prm.classes for prm in sub.params}
        for lit in (*sub.pre, *sub.post):
            for t in lit.args:
                if t.kind == "param" and t.suffix:
                    base = universe.domain(classes.get(t.value, ()))
                    derived = frozenset(m + t.suffix for m in base)
                    doms[_key(side, t)] = (derived & everything) or derived
    for t in consts:
        doms[_key("c", t)] = frozenset({t.value + t.suffix})
    return doms


@dataclass(frozen=True)
class Check:
    """How one precondition of q fares after p under the chosen binding."""

    literal: str
    status: str  # "established" | "violated" | "open"
    by: str = ""


@dataclass(frozen=True)
class Transition:
    edge: bool
    origin: str
    binding: dict[str, str]
    checks: tuple[Check, ...]
    reason: str = ""


def _same_atom(u: Unifier, lit: Literal, s: Literal) -> bool:
    """Is q's `lit` the atom of p's `s` under `u`? A wildcard in `s` (`not in(o, _)`) matches any argument."""
    return (lit.predicate == s.predicate and len(lit.args) == len(s.args)
            and all(b.kind == "any" or u.same(_key("q", a), _key("p", b))
                    for a, b in zip(lit.args, s.args, strict=False)))


def _conflict(universe: Universe, u: Unifier, lit: Literal, s: Literal) -> bool:
    """Does p's post-state literal `s` contradict q's precondition `lit` under `u`?"""
    if lit.positive != s.positive:
        return _same_atom(u, lit, s)
    if not (lit.positive and s.positive):
        return False
    group = universe.exclusive.get(lit.predicate)
    return group is not None and universe.exclusive.get(s.predicate) == group and not _same_atom(u, lit, s)


def compatibility(universe: Universe, p: Subtask, q: Subtask, max_leaves: int = 4096,
                  explain: bool = True) -> Transition:
    """Decide p -> q by transition compatibility; returns the best binding and per-literal checks
    (`explain=False`: no checks for a pair where p yields none of q's preconditions, as graph building needs)."""
    if not q.pre:
        return Transition(True, "compatibility", {}, (), f"{q.name} has no preconditions")
    state = post_state(p)
    options: list[list[int]] = []
    for lit in q.pre:
        options.append([i for i, s in enumerate(state) if s.predicate == lit.predicate
                        and s.positive == lit.positive and len(s.args) == len(lit.args)])
    if not explain and not any(options):
        return Transition(False, "", {}, (), f"{p.name} establishes no precondition of {q.name}")
    consts = [t for lit in (*state, *q.pre) for t in lit.args if t.kind == "const"]
    base = Unifier(_domains(universe, p, q, (*state, *q.pre), consts))
    best: tuple[tuple[int, int], Unifier, tuple[int | None, ...]] | None = None
    q_terms = {("q", prm.name) for prm in q.params} | {_key("c", t) for lit in q.pre for t in lit.args
                                                        if t.kind == "const"}
    leaves = 0

    def violations(u: Unifier) -> list[tuple[int, int]]:
        return [(qi, si) for qi, lit in enumerate(q.pre) for si, s in enumerate(state)
                if _conflict(universe, u, lit, s)]

    def search(i: int, u: Unifier, chosen: tuple[int | None, ...]) -> None:
        nonlocal best, leaves
        if leaves >= max_leaves:
            return
        if i == len(q.pre):
            leaves += 1
            established = sum(c is not None for c in chosen)
            # Prefer bindings that keep q's own terms apart (no "slice the knife"), then more support.
            score = (len({u.find(t) for t in q_terms}), established)
            if established and not violations(u) and (best is None or score > best[0]):
                best = (score, u, chosen)
            return
        lit = q.pre[i]
        for si in options[i]:
            trial = u.copy()
            pairs = zip(lit.args, state[si].args, strict=False)
            if all(b.kind == "any" or trial.union(_key("q", a), _key("p", b)) for a, b in pairs) \
                    and not violations(trial):
                search(i + 1, trial, (*chosen, si))
        search(i + 1, u, (*chosen, None))

    search(0, base, ())
    if best is not None:
        _, u, chosen = best
        checks = tuple(
            Check(lit.text(), "established" if si is not None else "open",
                  f"{p.name}: {state[si].text()}" if si is not None else "")
            for lit, si in zip(q.pre, chosen, strict=False))
        return Transition(True, "compatibility", u.binding(p, q), checks)
    # No edge: explain each precondition under the identity-free binding (q's parameters fresh).
    checks = []
    for qi, lit in enumerate(q.pre):
        clash = next((s for s in state if _conflict(universe, base, lit, s)), None)
        if clash is not None:
            checks.append(Check(lit.text(), "violated", f"{p.name} leaves {clash.text()}"))
        elif options[qi]:
            s = state[options[qi][0]]
            checks.append(Check(lit.text(), "violated",
                                f"{p.name} yields {s.text()}, but every binding (within the meta-classes) that "
                                f"matches it leaves another precondition violated"))
        else:
            checks.append(Check(lit.text(), "open", f"{p.name} does not establish it"))
    return Transition(False, "", {}, tuple(checks), f"no binding lets {p.name} establish a precondition of "
                      f"{q.name} without contradicting one")


def _first_arg_classes(universe: Universe, sub: Subtask, lit: Literal) -> frozenset[str]:
    if not lit.args:
        return frozenset({""})
    t = lit.args[0]
    if t.kind == "const":
        return universe.member_classes.get(t.value + t.suffix, frozenset({"?" + t.value}))
    if t.suffix:
        return frozenset({"*"})
    prm = next((x for x in sub.params if x.name == t.value), None)
    return frozenset(prm.classes) if prm else frozenset({"*"})


def candidate_pairs(universe: Universe, subtasks: Sequence[Subtask]) -> dict[int, set[int]]:
    """For each p (index), the q's that share an interacting (predicate, polarity, class) key."""
    index: dict[tuple[str, bool, str], list[int]] = defaultdict(list)
    wildcard: dict[tuple[str, bool], list[int]] = defaultdict(list)
    for qi, q in enumerate(subtasks):
        for lit in q.pre:
            for c in _first_arg_classes(universe, q, lit):
                if c == "*":
                    wildcard[(lit.predicate, lit.positive)].append(qi)
                else:
                    index[(lit.predicate, lit.positive, c)].append(qi)
    out: dict[int, set[int]] = {}
    for pi, p in enumerate(subtasks):
        found: set[int] = set()
        for lit in post_state(p):
            found.update(wildcard.get((lit.predicate, lit.positive), ()))
            for c in _first_arg_classes(universe, p, lit):
                if c == "*":
                    found.update(qi for (pred, pos, _), qs in index.items()
                                 if pred == lit.predicate and pos == lit.positive for qi in qs)
                    continue
                for oc in universe.overlap.get(c, frozenset({c})) if c else ("",):
                    found.update(index.get((lit.predicate, lit.positive, oc), ()))
        out[pi] = found
    return out


def apply_overrides(names: Sequence[str], edges: dict[tuple[str, str], Edge],
                    overrides: Sequence[EdgeOverride]) -> dict[tuple[str, str], Edge]:
    def expand(pattern: str) -> Sequence[str]:
        return names if pattern == "*" else [pattern]

    for ov in overrides:
        if ov.kind != "allow":
            continue
        for s in expand(ov.source):
            for t in expand(ov.target):
                edges.setdefault((s, t), Edge(source=s, target=t, origin="allow"))
    for ov in overrides:
        if ov.kind == "forbid":
            for s in expand(ov.source):
                for t in expand(ov.target):
                    edges.pop((s, t), None)
    return edges


def build_edges(universe: Universe, subtasks: Sequence[Subtask], overrides: Sequence[EdgeOverride]) -> list[Edge]:
    """All edges of the task graph, in a stable order (source order of p, then q)."""
    edges: dict[tuple[str, str], Edge] = {}
    no_pre = [qi for qi, q in enumerate(subtasks) if not q.pre]
    for pi, qis in candidate_pairs(universe, subtasks).items():
        p = subtasks[pi]
        for qi in sorted(qis | set(no_pre)):
            q = subtasks[qi]
            tr = compatibility(universe, p, q, explain=False)
            if tr.edge:
                edges[(p.name, q.name)] = Edge(
                    source=p.name, target=q.name, origin="compatibility", binding=tr.binding,
                    established=tuple(c.by for c in tr.checks if c.status == "established"))
    return list(apply_overrides([s.name for s in subtasks], edges, overrides).values())


def build_edges_naive(universe: Universe, subtasks: Sequence[Subtask], overrides: Sequence[EdgeOverride]) -> list[Edge]:
    """Reference construction over all ordered pairs (for tests and the benchmark)."""
    edges: dict[tuple[str, str], Edge] = {}
    for p in subtasks:
        for q in subtasks:
            tr = compatibility(universe, p, q, explain=False)
            if tr.edge:
                edges[(p.name, q.name)] = Edge(source=p.name, target=q.name, origin="compatibility",
                                               binding=tr.binding)
    return list(apply_overrides([s.name for s in subtasks], edges, overrides).values())


def start_nodes(domain: Domain) -> list[str]:
    """Subtasks whose preconditions the initial state (`init`) does not contradict."""
    universe = universe_of(domain)
    init = Subtask(name="<init>", label="", params=(), post=domain.init)
    out = []
    for sub in domain.subtasks:
        consts = [t for lit in (*domain.init, *sub.pre) for t in lit.args if t.kind == "const"]
        u = Unifier(_domains(universe, init, sub, (), consts))
        if not any(_conflict(universe, u, lit, s) for lit in sub.pre for s in domain.init):
            out.append(sub.name)
    return out


def universe_of(domain: Domain) -> Universe:
    return Universe.build({m.name: m.members for m in domain.metaclasses},
                          [g.predicates for g in domain.exclusive])


def explain(domain: Domain, source: str, target: str) -> Transition:
    """Why `source -> target` is or is not an edge, overrides included."""
    subs = domain.subtask_by_name
    tr = compatibility(universe_of(domain), subs[source], subs[target])
    for ov in domain.overrides:
        hits = ov.source in ("*", source) and ov.target in ("*", target)
        if hits and ov.kind == "forbid":
            why = f": {ov.reason}" if ov.reason else ""
            return Transition(False, "forbid", tr.binding, tr.checks,
                              f"forbidden by 'forbid {ov.source} -> {ov.target}'{why}")
    if not tr.edge:
        for ov in domain.overrides:
            if ov.kind == "allow" and ov.source in ("*", source) and ov.target in ("*", target):
                why = f": {ov.reason}" if ov.reason else ""
                return Transition(True, "allow", {}, tr.checks, f"allowed by 'allow {ov.source} -> {ov.target}'{why}")
    return tr
