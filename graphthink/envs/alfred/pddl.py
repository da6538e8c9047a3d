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

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

from graphthink.domain import resource
from graphthink.envs.alfred.types import CLOSE, GOTO, OPEN, PICKUP, PUT, SLICE, TOGGLE_OFF, TOGGLE_ON, Feedback
from graphthink.envs.alfred.world import AlfredWorld
from gtdomain.ir import Literal

FIXED_DOMAIN = resource("domains/data/alfred_fixed.pddl")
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
    """The task goal grounded over the scene's finite typed domain: a disjunction of conjunctions of atoms
    (`exists o of type Apple, r of type CounterTop: inReceptacle(o, r)` = `or` over the apples and counters).
    An atom ("not", "(p a b)") is a negated one."""

    alternatives: tuple[tuple[Atom, ...], ...]

    def text(self) -> str:
        def one(a: Atom) -> str:
            return f"(not {a[1]})" if a[0] == "not" else f"({' '.join(a)})"

        alts = [f"(and {' '.join(one(a) for a in conj)})" for conj in self.alternatives]
        return f"(or {' '.join(alts)})" if alts else "(or)"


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
              name: str = "task", include_failed: bool = False) -> PddlTask:
    """The PDDL plan of the successful actions in `trace` (executed from `initial`, which is not modified) and
    the problem: the initial scene, and the goal literals (bound by `values`) as a goal over its instances.
    `include_failed`: also translate the first action the world refused (when its arguments are instance ids)
    and stop there, so that the validator can confirm alfred.pddl refuses it too."""
    w = initial
    tr = _Tracker(w)
    plan: list[Atom] = []
    pending: dict[str, list[tuple[str, str]]] = {}  # object -> [(flag, receptacle where it happened)]
    slices: list[tuple[str, str, str]] = []  # (slice id, slice type, parent object)
    loc = w.location
    held: str | None = w.held
    for fb in trace:
        if not fb.ok:
            refused = _refused(fb, tr, w, loc, held) if include_failed else None
            if refused is not None:
                plan.append(refused)
                break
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
                kind = "PickupReceptacleObject" if tr.type[s] in w.cls.movable else "PickupObject"
                plan.append((kind, AGENT, here, pname(s), pname(p)))
            else:
                plan.append(("PickupObjectFromReceptacleObject", AGENT, here, pname(s), pname(p),
                             pname(tr.fixed(p) or "")))
            where = p if p in w.receptacles else tr.fixed(p)
            tr.parent[s] = None
            held = s
            for flag, rec in pending.pop(s, []):  # taken out of the appliance that changed it
                if rec == where:
                    plan.append((_FLAG_ACTION[flag], AGENT, here, pname(rec), pname(s)))
        elif a == PUT:
            r = fb.parent or ""
            if r in w.receptacles:
                kind = "PutReceptacleObject" if tr.type[s] in w.cls.movable else "PutObject"
                plan.append((kind, AGENT, here, pname(s), pname(r), tname(tr.type[s]), tname(w.receptacles[r].type)))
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
            box = tr.parent.get(s)
            if box in w.receptacles:
                plan.append(("SliceObject", AGENT, here, pname(s), pname(held or ""), pname(box or "")))
            else:
                plan.append(("SliceObjectInReceptacleObject", AGENT, here, pname(s), pname(held or ""),
                             pname(box or ""), pname(tr.fixed(s) or "")))
            for kind, sid in fb.changes:
                if kind == "created":
                    stype = sid.split("|")[0]
                    slices.append((sid, stype, s))
                    tr.type[sid] = stype
                    tr.parent[sid] = tr.parent[s]
            tr.parent.pop(s, None)
    objects, init = _scene(w, slices)
    return PddlTask(name, objects, init, _goal(w, goal, values, slices), tuple(plan))


def _refused(fb: Feedback, tr: _Tracker, w: AlfredWorld, loc: int, held: str | None) -> Atom | None:
    """The PDDL counterpart of an action the world refused, or None when it names a type, not an instance."""
    a, t, r = fb.action.name, fb.action.target, fb.action.receptacle
    known = set(tr.parent) | set(w.receptacles) | set(w.devices)
    if t not in known or (r is not None and r not in known):
        return None
    here = loc_name(loc)
    if a in (OPEN, CLOSE) and t in w.receptacles:
        return (a, AGENT, here, pname(t))
    if a == PICKUP and tr.parent.get(t) is not None:
        return ("PickupObject", AGENT, here, pname(t), pname(tr.fixed(t) or tr.parent[t] or ""))
    if a == PUT and r in w.receptacles:
        return ("PutObject", AGENT, here, pname(t), pname(r), tname(tr.type[t]), tname(w.receptacles[r].type))
    if a == SLICE and tr.parent.get(t) is not None and held is not None:
        return ("SliceObject", AGENT, here, pname(t), pname(held), pname(tr.fixed(t) or ""))
    return None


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
                init += [("inReceptacleObject", n, pname(o.parent)), ("inAnyReceptacleObject", n),
                         ("isReceptacleObjectFull", pname(o.parent))]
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


def _goal(w: AlfredWorld, goal: Sequence[Literal], values: Mapping[str, str],
          slices: Sequence[tuple[str, str, str]]) -> Goal:
    slots: list[str] = []
    for lit in goal:
        for t in lit.args:
            slot = t.ground(dict(values))
            if slot not in slots:
                slots.append(slot)

    def candidates(slot: str) -> list[str]:
        if "|" in slot:
            return [slot]
        return w.instances(slot) + [sid for sid, stype, _ in slices if stype == slot]

    fixed = {r.type for r in w.plan.receptacles}
    alternatives: list[tuple[Atom, ...]] = []
    counted = {lit.args[0].ground(dict(values)): lit.count for lit in goal if lit.count > 1 and lit.args}
    pools = [list(itertools.combinations(candidates(s), counted.get(s, 1))) for s in slots]
    for combo in itertools.product(*pools):
        inst = dict(zip(slots, combo, strict=True))
        conj: list[Atom] = []
        for lit in goal:
            names = [t.ground(dict(values)) for t in lit.args]
            firsts = inst[names[0]] if names else ("",)
            rest = [pname(inst[n][0]) for n in names[1:]]
            for first in firsts[: max(lit.count, 1)] if names else ("",):
                f = pname(first)
                if lit.predicate == "in":
                    atom: Atom = ("inReceptacle" if names[1] in fixed else "inReceptacleObject", f, rest[0])
                elif lit.predicate == "holding":
                    atom = ("holds", AGENT, f)
                elif lit.predicate == "hand_empty":
                    atom = ("holdsAny", AGENT)
                else:
                    atom = (_GOAL_PRED[lit.predicate], f)
                positive = lit.positive != (lit.predicate == "hand_empty")
                conj.append(atom if positive else ("not", f"({' '.join(atom)})"))
        alternatives.append(tuple(conj))
    return Goal(tuple(alternatives))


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
        from unified_planning.shortcuts import And, Not, Or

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

        def expr(atom: Atom):
            if atom[0] == "not":
                inner = atom[1][1:-1].split()
                return Not(p.fluent(inner[0].lower())(*(objs[a.lower()] for a in inner[1:])))
            return p.fluent(atom[0].lower())(*(objs[a.lower()] for a in atom[1:]))

        p.add_goal(Or(*(And(*(expr(a) for a in conj)) for conj in task.goal.alternatives)))
        plan = SequentialPlan([ActionInstance(p.action(a[0].lower()), tuple(objs[x.lower()] for x in a[1:]))
                               for a in task.plan])
        return p, plan

    def validate(self, task: PddlTask) -> PddlVerdict:
        """(valid, reason): valid when every action is applicable in turn and the goal holds at the end."""
        p, plan = self.build(task)
        return _verdict(self.validator.validate(p, plan))

    def validate_text(self, task: PddlTask, workdir: Path) -> PddlVerdict:
        """The slow path through files: write problem.pddl and plan.txt, parse both with PDDLReader, validate."""
        from unified_planning.io import PDDLReader

        workdir.mkdir(parents=True, exist_ok=True)
        (workdir / "problem.pddl").write_text(task.problem_text(), encoding="utf-8")
        (workdir / "plan.txt").write_text(task.plan_text(), encoding="utf-8")
        reader = PDDLReader()
        p = reader.parse_problem(str(FIXED_DOMAIN), str(workdir / "problem.pddl"))
        plan = reader.parse_plan(p, str(workdir / "plan.txt"))
        return _verdict(self.validator.validate(p, plan))


class PddlVerdict(NamedTuple):
    """unified-planning's ValidationResult, read: `valid`, else `reason` (the FailedValidationReason, or the
    status when there is none, in lower case; `: <action>` names the inapplicable action)."""

    valid: bool
    reason: str = ""


def _verdict(res) -> PddlVerdict:  # res: unified_planning ValidationResult
    if res.status.name == "VALID":
        return PddlVerdict(True)
    reason = (res.reason.name if res.reason is not None else res.status.name).lower()
    if res.inapplicable_action is not None:
        return PddlVerdict(False, f"{reason}: {res.inapplicable_action}")
    return PddlVerdict(False, reason)
