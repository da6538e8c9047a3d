"""Cross-check against ALFRED's own semantics: executed traces -> alfred.pddl plan + problem, validated with
unified-planning's sequential plan validator on the corrected domain (domains/data/alfred_fixed.pddl).

    task = translate(initial_world, feedbacks, goal_literals, values)   # PddlTask: problem text, plan text
    ok, reason = Validator().validate(task)

World actions map 1:1 onto alfred.pddl actions except where ALFRED's PDDL abstracts a state change: the
microwave / faucet toggles and closing the fridge have no PDDL action; the heat/clean/cool they cause is
emitted as HeatObject / CleanObject / CoolObject when the agent takes the object out again (the agent stands
at that appliance holding the object, which is exactly what alfred.pddl's abstract actions require).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from compiler.ir import Literal
from graphthink.envs.alfred.data import REPO_ROOT
from graphthink.envs.alfred.types import CLOSE, GOTO, OPEN, PICKUP, PUT, SLICE, TOGGLE_OFF, TOGGLE_ON, Feedback
from graphthink.envs.alfred.world import AlfredWorld

FIXED_DOMAIN = REPO_ROOT / "domains" / "data" / "alfred_fixed.pddl"
AGENT = "agent0"
DOMAIN_CONSTANTS = {"SinkBasinType", "BathtubBasinType", "MicrowaveType", "FridgeType", "KnifeType",
                    "ButterKnifeType"}
_FLAG_ACTION = {"hot": "HeatObject", "cold": "CoolObject", "clean": "CleanObject"}
_GOAL_PRED = {"hot": "isHot", "cold": "isCool", "clean": "isClean", "sliced": "isSliced", "is_on": "isOn",
              "opened": "opened"}

Atom = tuple[str, ...]


def pname(iid: str) -> str:
    """A PDDL name for an instance id: "Apple|1" -> "Apple_1"."""
    return iid.replace("|", "_")


def loc_name(loc: int) -> str:
    return f"loc_{loc}"


def tname(type_name: str) -> str:
    return type_name + "Type"


@dataclass(frozen=True)
class Goal:
    """`(exists (vars) (and atoms (not (= a b))...))`; a var is ("?v0", "obj")."""

    variables: tuple[tuple[str, str], ...]
    atoms: tuple[Atom, ...]
    distinct: tuple[tuple[str, str], ...] = ()

    def text(self) -> str:
        body = " ".join(f"({' '.join(a)})" for a in self.atoms)
        body += "".join(f" (not (= {a} {b}))" for a, b in self.distinct)
        inner = f"(and {body})"
        if not self.variables:
            return inner
        return f"(exists ({' '.join(f'{v} - {t}' for v, t in self.variables)}) {inner})"


@dataclass(frozen=True)
class PddlTask:
    name: str
    objects: tuple[tuple[str, str], ...]  # (name, pddl type)
    init: tuple[Atom, ...]
    goal: Goal
    plan: tuple[Atom, ...]  # (action, args...)

    def problem_text(self) -> str:
        by_type: dict[str, list[str]] = {}
        for n, t in self.objects:
            by_type.setdefault(t, []).append(n)
        objs = "\n   ".join(f"{' '.join(ns)} - {t}" for t, ns in by_type.items())
        init = "\n   ".join(f"({' '.join(a)})" for a in self.init)
        return (f"(define (problem {self.name}) (:domain alfred)\n (:objects\n   {objs})\n (:init\n   {init}\n"
                f"   (= (total-cost) 0))\n (:goal {self.goal.text()})\n (:metric minimize (total-cost)))\n")

    def plan_text(self) -> str:
        return "".join(f"({' '.join(a)})\n" for a in self.plan)


class _Tracker:
    """Replays world feedback to know, at each step, each object's parent, for the PDDL arguments."""

    def __init__(self, world: AlfredWorld) -> None:
        self.world = world
        self.parent = {o.id: o.parent for o in world.objects.values() if not o.gone}
        self.type = {o.id: o.type for o in world.objects.values()}

    def fixed(self, iid: str) -> str | None:
        """The fixed receptacle an object stands in (through portable containers)."""
        p = self.parent.get(iid)
        while p is not None and p not in self.world.receptacles:
            p = self.parent.get(p)
        return p


def translate(initial: AlfredWorld, trace: Sequence[Feedback], goal: Sequence[Literal], values: Mapping[str, str],
              name: str = "task") -> PddlTask:
    """The PDDL plan of the successful actions in `trace` (executed from `initial`, which is not modified) and
    the problem: the initial scene, and the goal literals (bound by `values`) as an existential goal."""
    w = initial
    tr = _Tracker(w)
    plan: list[Atom] = []
    pending: dict[str, list[tuple[str, str]]] = {}  # object -> [(flag, receptacle where it happened)]
    slices: list[tuple[str, str, str]] = []  # (slice id, slice type, parent object)
    loc = w.location
    held: str | None = w.held
    for fb in trace:
        if not fb.ok:
            continue
        a, s = fb.action.name, fb.subject or ""
        here = loc_name(fb.location)
        if a == GOTO:
            if fb.location != loc:
                plan.append(("GotoLocation", AGENT, loc_name(loc), here, pname(w.receptacles_at(fb.location)[0])))
            loc = fb.location
        elif a in (OPEN, CLOSE):
            plan.append((a, AGENT, here, pname(s)))
            for flag, oid in fb.changes:
                pending.setdefault(oid, []).append((flag, s))
        elif a == PICKUP:
            p = fb.parent or ""
            if p in w.receptacles:
                plan.append(("PickupObject", AGENT, here, pname(s), pname(p)))
            else:
                plan.append(("PickupObjectFromReceptacleObject", AGENT, here, pname(s), pname(p),
                             pname(tr.fixed(p) or "")))
            tr.parent[s] = None
            held = s
            for flag, rec in pending.pop(s, []):
                plan.append((_FLAG_ACTION[flag], AGENT, here, pname(rec), pname(s)))
        elif a == PUT:
            r = fb.parent or ""
            if r in w.receptacles:
                plan.append(("PutObject", AGENT, here, pname(s), pname(r), tname(tr.type[s]),
                             tname(w.receptacles[r].type)))
            else:
                plan.append(("PutObjectInReceptacleObject", AGENT, here, tname(tr.type[s]), pname(s), pname(r),
                             pname(tr.fixed(r) or ""), tname(tr.type[r])))
            tr.parent[s] = r
            held = None
            for flag, oid in fb.changes:
                pending.setdefault(oid, []).append((flag, tr.fixed(oid) or r))
        elif a in (TOGGLE_ON, TOGGLE_OFF):
            if s in w.devices and w.devices[s].type != "Faucet":
                plan.append(("ToggleObject", AGENT, here, pname(s)))
            for flag, oid in fb.changes:
                pending.setdefault(oid, []).append((flag, s if s in w.receptacles else tr.fixed(oid) or ""))
        elif a == SLICE:
            plan.append(("SliceObject", AGENT, here, pname(s), pname(held or ""), pname(tr.fixed(s) or "")))
            for kind, sid in fb.changes:
                if kind == "created":
                    stype = sid.split("|")[0]
                    slices.append((sid, stype, s))
                    tr.type[sid] = stype
                    tr.parent[sid] = tr.parent[s]
            tr.parent.pop(s, None)
    objects, init = _scene(w, slices)
    return PddlTask(name, objects, init, _goal(w, goal, values), tuple(plan))


def _scene(w: AlfredWorld, slices: Sequence[tuple[str, str, str]]) -> tuple[tuple[tuple[str, str], ...],
                                                                             tuple[Atom, ...]]:
    cls = w.cls
    objects: list[tuple[str, str]] = [(AGENT, "agent")]
    init: list[Atom] = [("atLocation", AGENT, loc_name(w.location))]
    objects += [(loc_name(i), "location") for i in range(len(w.plan.poses))]
    rtypes, otypes = set(), set()
    for r in w.plan.receptacles:
        objects.append((pname(r.id), "receptacle"))
        rtypes.add(r.type)
        init += [("receptacleAtLocation", pname(r.id), loc_name(r.location)), ("receptacleType", pname(r.id),
                                                                               tname(r.type))]
        if r.openable:
            init.append(("openable", pname(r.id)))
        if r.id in w.opened:
            init.append(("opened", pname(r.id)))

    def props(name: str, otype: str) -> list[Atom]:
        out: list[Atom] = [("objectType", name, tname(otype))]
        for flag, members in (("pickupable", cls.pickupable | cls.movable), ("heatable", cls.heatable),
                              ("coolable", cls.coolable), ("cleanable", cls.cleanable),
                              ("sliceable", cls.sliceable), ("isReceptacleObject", cls.movable)):
            if otype in members:
                out.append((flag, name))
        return out

    for o in w.objects.values():
        if o.gone:
            continue
        n = pname(o.id)
        objects.append((n, "obj"))
        otypes.add(o.type)
        init += props(n, o.type)
        loc = w.location_of(o.id)
        if o.parent is None:
            init += [("holds", AGENT, n), ("holdsAny", AGENT)]
        else:
            init.append(("objectAtLocation", n, loc_name(loc if loc is not None else 0)))
            fixed = o.parent if o.parent in w.receptacles else None
            if fixed is None:
                init.append(("inReceptacleObject", n, pname(o.parent)))
                anc = [a for a in w.ancestors(o.id) if a in w.receptacles]
                fixed = anc[0] if anc else None
            if fixed is not None:
                init.append(("inReceptacle", n, pname(fixed)))
        for flag, pred in (("hot", "isHot"), ("cold", "isCool"), ("clean", "isClean")):
            if getattr(o, flag):
                init.append((pred, n))
    for sid, stype, parent in slices:
        n = pname(sid)
        objects.append((n, "obj"))
        otypes.add(stype)
        init += [*props(n, stype), ("sliceOf", n, pname(parent))]
    for d in w.plan.devices:
        if d.type == "Faucet":
            continue
        n = pname(d.id)
        objects.append((n, "obj"))
        otypes.add(d.type)
        init += [("objectType", n, tname(d.type)), ("toggleable", n), ("objectAtLocation", n, loc_name(d.location))]
        if d.id in w.on:
            init.append(("isOn", n))
    for rt in sorted(rtypes):
        for ot in sorted(otypes):
            if cls.can_contain(rt, ot):
                init.append(("canContain", tname(rt), tname(ot)))
    for mt in sorted(otypes & cls.movable):
        for ot in sorted(otypes):
            if cls.can_contain(mt, ot):
                init.append(("canContainObject", tname(mt), tname(ot)))
    objects += [(tname(t), "rtype") for t in sorted(rtypes) if tname(t) not in DOMAIN_CONSTANTS]
    objects += [(tname(t), "otype") for t in sorted(otypes) if tname(t) not in DOMAIN_CONSTANTS]
    return tuple(objects), tuple(init)


def _goal(w: AlfredWorld, goal: Sequence[Literal], values: Mapping[str, str]) -> Goal:
    variables: list[tuple[str, str]] = []
    atoms: list[Atom] = []
    distinct: list[tuple[str, str]] = []
    slot_var: dict[str, str] = {}

    def var(slot: str) -> str:
        if "|" in slot:
            return pname(slot)
        if slot not in slot_var:
            v = f"?v{len(variables)}"
            slot_var[slot] = v
            fixed = slot in {r.type for r in w.plan.receptacles}
            variables.append((v, "receptacle" if fixed else "obj"))
            atoms.append(("receptacleType" if fixed else "objectType", v, tname(slot)))
        return slot_var[slot]

    def fresh(slot: str) -> str:
        v = f"?v{len(variables)}"
        variables.append((v, "obj"))
        atoms.append(("objectType", v, tname(slot)))
        return v

    for lit in goal:
        slots = [t.ground(dict(values)) for t in lit.args]
        firsts = [var(slots[0])] + [fresh(slots[0]) for _ in range(lit.count - 1)] if slots else []
        if lit.count > 1:
            distinct += [(a, b) for i, a in enumerate(firsts) for b in firsts[i + 1:]]
        rest = [var(s) for s in slots[1:]]
        for first in firsts or [""]:
            if lit.predicate == "in":
                fixed = slots[1] in {r.type for r in w.plan.receptacles}
                atom: Atom = ("inReceptacle" if fixed else "inReceptacleObject", first, rest[0])
            elif lit.predicate == "holding":
                atom = ("holds", AGENT, first)
            elif lit.predicate == "hand_empty":
                atom = ("holdsAny", AGENT)
                lit = lit.model_copy(update={"positive": not lit.positive})
            else:
                atom = (_GOAL_PRED[lit.predicate], first)
            atoms.append(atom if lit.positive else ("not", f"({' '.join(atom)})"))
    return Goal(tuple(variables), tuple(atoms), tuple(distinct))


class Validator:
    """unified-planning's sequential plan validator on the corrected domain; the domain is parsed once and
    each task's problem is built through the UP API (the same content as `PddlTask.problem_text()`)."""

    def __init__(self, domain_path: Path = FIXED_DOMAIN) -> None:
        from unified_planning.io import PDDLReader
        from unified_planning.shortcuts import PlanValidator, get_environment

        get_environment().credits_stream = None
        self.reader = PDDLReader()
        self.domain = self.reader.parse_problem(str(domain_path))
        self.validator = PlanValidator(name="sequential_plan_validator")

    def build(self, task: PddlTask):  # -> (up.model.Problem, up.plans.SequentialPlan)
        import unified_planning.model as m
        from unified_planning.plans import ActionInstance, SequentialPlan
        from unified_planning.shortcuts import And, Equals, Exists, Not, Variable

        p = self.domain.clone()
        p.name = task.name
        # PDDLReader lower-cases every name (PDDL is case-insensitive); so do we.
        types = {t.name: t for t in p.user_types}
        objs = {o.name: o for o in p.all_objects}
        for n, t in task.objects:
            if n.lower() not in objs:
                objs[n.lower()] = m.Object(n.lower(), types[t])
                p.add_object(objs[n.lower()])
        for atom in task.init:
            p.set_initial_value(p.fluent(atom[0].lower())(*(objs[a.lower()] for a in atom[1:])), True)
        if p.has_fluent("total-cost"):
            p.set_initial_value(p.fluent("total-cost")(), 0)
        vars_ = {v: Variable(v[1:], types[t]) for v, t in task.goal.variables}

        def term(a: str):
            return vars_[a] if a.startswith("?") else objs[a.lower()]

        def expr(atom: Atom):
            if atom[0] == "not":
                inner = atom[1][1:-1].split()
                return Not(p.fluent(inner[0].lower())(*(term(a) for a in inner[1:])))
            return p.fluent(atom[0].lower())(*(term(a) for a in atom[1:]))

        body = And(*(expr(a) for a in task.goal.atoms), *(Not(Equals(term(a), term(b)))
                                                          for a, b in task.goal.distinct))
        p.add_goal(Exists(body, *vars_.values()) if vars_ else body)
        plan = SequentialPlan([ActionInstance(p.action(a[0].lower()), tuple(objs[x.lower()] for x in a[1:]))
                               for a in task.plan])
        return p, plan

    def validate(self, task: PddlTask) -> tuple[bool, str]:
        """(valid, reason): valid when every action is applicable in turn and the goal holds at the end."""
        p, plan = self.build(task)
        res = self.validator.validate(p, plan)
        ok = res.status.name == "VALID"
        return ok, "" if ok else str(res.reason or res.status.name)

    def validate_text(self, task: PddlTask, workdir: Path) -> tuple[bool, str]:
        """The slow path through files: write problem.pddl and plan.txt, parse both with PDDLReader, validate."""
        from unified_planning.io import PDDLReader

        workdir.mkdir(parents=True, exist_ok=True)
        (workdir / "problem.pddl").write_text(task.problem_text(), encoding="utf-8")
        (workdir / "plan.txt").write_text(task.plan_text(), encoding="utf-8")
        reader = PDDLReader()
        p = reader.parse_problem(str(FIXED_DOMAIN), str(workdir / "problem.pddl"))
        plan = reader.parse_plan(p, str(workdir / "plan.txt"))
        res = self.validator.validate(p, plan)
        ok = res.status.name == "VALID"
        return ok, "" if ok else str(res.reason or res.status.name)
