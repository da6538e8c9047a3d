"""The symbolic ALFRED world: one AI2-THOR floor plan, seeded object placement, ALFRED's physical rules.

Receptacle instances and their standing poses come from alfworld's layouts (`FloorPlanN-openable.json`);
which object types exist from `FloorPlanN-objects.json`; where they may lie from VAL_RECEPTACLE_OBJECTS.
Every interaction is by instance id ("Apple|2"); a type is accepted where ALFRED's low-level policy would
pick "the one in view". Heat, cool and clean are inferred from state, as ALFRED does: an object in the
microwave when it is switched on becomes hot; in the fridge when it is closed, cold; in a sink or bathtub
basin when its faucet is switched on, clean. Like ALFRED's thor_env (heated_objects, cooled_objects,
cleaned_objects), the three are independent and never undone: a cooled egg heated later is hot and cold.

The nine AI2-THOR interactions of domains/alfred_novel.gt (BreakObject, FillObjectWithLiquid, ...) follow
AI2-THOR's object metadata (graphthink/envs/alfred/thor.py) and leave flags of the same kind: broken, filled,
emptied, thrown, dirty, cooked, used_up, dropped, pushed (dirty records that the object was made dirty;
DirtyObject also clears clean, washing sets clean again). A thrown object lands in the receptacle the agent
faces (its last GotoLocation) when that one can hold it, else on the floor of this location, like a dropped one.
"""

from __future__ import annotations

import random
import zlib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from graphthink.envs.alfred.data import SLICES_PER_OBJECT, Classes, FloorPlan, classes, floor_plan
from graphthink.envs.alfred.goals import check_literals
from graphthink.envs.alfred.thor import HEAT_SOURCES, THOR_PROPERTIES, WATER_SOURCES
from graphthink.envs.alfred.types import (
    AFFORDANCE,
    BREAK,
    CLOSE,
    COOK,
    DIRTY,
    DROP,
    EMPTY,
    FILL,
    GOTO,
    HALLUCINATION,
    INVALID,
    NOT_VISIBLE,
    OPEN,
    PICKUP,
    PRECONDITION,
    PUSH,
    PUT,
    SLICE,
    THROW,
    TOGGLE_OFF,
    TOGGLE_ON,
    USE_UP,
    Action,
    Feedback,
    GoalReport,
    Observation,
    Seen,
)
from gtdomain.ir import Domain, Literal, TaskType

KNIVES = ("Knife", "ButterKnife")
BASINS = ("SinkBasin", "BathtubBasin")
INSTANCE_COUNTS = (1, 2, 3)  # how many instances of a present type a placement draws
_COUNT_WEIGHTS = (0.45, 0.35, 0.20)


@dataclass(frozen=True)
class PerceptionNoise:
    """Seeded detector noise: each visible object is missed with `miss`, reported in a wrong receptacle at
    the same location with `wrong_relation`. Interactions are unaffected; only what the agent is told."""

    miss: float = 0.0
    wrong_relation: float = 0.0
    seed: int = 0


NOVEL_FLAGS = ("broken", "filled", "emptied", "thrown", "dirty", "cooked", "used_up", "dropped", "pushed")
FLAGS = ("hot", "cold", "clean", "sliced", *NOVEL_FLAGS)  # per-object state flags (goal predicates of the same name)


class _Obj:
    __slots__ = ("gone", "id", "parent", "type", *FLAGS)

    def __init__(self, oid: str, otype: str, parent: str | None) -> None:
        self.id, self.type, self.parent = oid, otype, parent
        self.gone = False
        for f in FLAGS:
            setattr(self, f, False)


class AlfredWorld:
    """A floor plan with objects placed by `seed`. Mutable: `step(action)` changes it; `copy()` is cheap."""

    def __init__(self, plan: FloorPlan, seed: int, noise: PerceptionNoise | None = None) -> None:
        self.plan, self.seed, self.noise = plan, seed, noise
        self.cls: Classes = classes()
        self.receptacles = {r.id: r for r in plan.receptacles}
        self.devices = {d.id: d for d in plan.devices}
        self._at_loc: dict[int, list[str]] = {}
        for r in plan.receptacles:
            self._at_loc.setdefault(r.location, []).append(r.id)
        self._dev_at: dict[int, list[str]] = {}
        for d in plan.devices:
            self._dev_at.setdefault(d.location, []).append(d.id)
        self.objects: dict[str, _Obj] = {}
        self.children: dict[str, dict[str, None]] = {}  # parent id -> ordered set of object ids
        self.opened: set[str] = set()
        self.on: set[str] = set()
        self.held: str | None = None
        self.floor: dict[str, int] = {}  # thrown / dropped objects lying on the floor -> their location
        self.facing: str | None = None  # the instance of the last GotoLocation (where a throw lands)
        self.steps = 0
        self.nav_cost = 0
        self.history: list[Feedback] = []
        self._type_cache: dict[str, frozenset[str]] = {}
        self._noise_rng = random.Random(zlib.crc32(f"{plan.name}|{seed}|{noise.seed}".encode())) if noise else None
        rng = random.Random(zlib.crc32(f"{plan.name}|{seed}".encode()))
        self._place(rng)
        self.location = rng.choice(sorted(self._at_loc))
        self.start_location = self.location

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_floor_plan(cls, name: str, seed: int, noise: PerceptionNoise | None = None) -> AlfredWorld:
        """`AlfredWorld.from_floor_plan("FloorPlan1", seed=0)`; raises KeyError for an unknown floor plan."""
        return cls(floor_plan(name), seed, noise)

    def _place(self, rng: random.Random) -> None:
        c = self.cls
        placeable = sorted(t for t in self.plan.object_types
                           if (t in c.pickupable or t in c.movable) and not t.endswith("Sliced"))
        for t in placeable:
            hosts = [r.id for r in self.plan.receptacles if c.can_contain(r.type, t)]
            if not hosts:
                continue
            n = rng.choices(INSTANCE_COUNTS, _COUNT_WEIGHTS)[0]
            for i in range(1, n + 1):
                self._add(f"{t}|{i}", t, rng.choice(hosts))

    def _add(self, oid: str, otype: str, parent: str | None) -> _Obj:
        o = _Obj(oid, otype, parent)
        self.objects[oid] = o
        if parent is not None:
            self.children.setdefault(parent, {})[oid] = None
        return o

    def copy(self) -> AlfredWorld:
        w = object.__new__(AlfredWorld)
        w.__dict__.update(self.__dict__)
        w.objects = {}
        for k, o in self.objects.items():
            n = _Obj(o.id, o.type, o.parent)
            n.gone = o.gone
            for f in FLAGS:
                setattr(n, f, getattr(o, f))
            w.objects[k] = n
        w.children = {k: dict(v) for k, v in self.children.items()}
        w.opened, w.on, w.history = set(self.opened), set(self.on), list(self.history)
        w.floor = dict(self.floor)
        if self._noise_rng is not None:
            w._noise_rng = random.Random()
            w._noise_rng.setstate(self._noise_rng.getstate())
        return w

    # ------------------------------------------------------------------ scene knowledge
    @property
    def name(self) -> str:
        return self.plan.name

    def kind(self, name: str) -> str | None:
        """"object", "receptacle" or "device" for a type or instance id present in the scene, else None."""
        if name in self.objects or name in self._types("object"):
            return "object"
        if name in self.receptacles or name in self._types("receptacle"):
            return "receptacle"
        if name in self.devices or name in self._types("device"):
            return "device"
        return None

    def _types(self, kind: str) -> frozenset[str]:
        cache = self._type_cache
        if kind not in cache:
            if kind == "object":
                base = {o.type for o in self.objects.values()}
                cache[kind] = frozenset(base | {t + "Sliced" for t in base if t in self.cls.sliceable})
            elif kind == "receptacle":
                cache[kind] = frozenset(r.type for r in self.plan.receptacles)
            else:
                cache[kind] = frozenset(d.type for d in self.plan.devices)
        return cache[kind]

    def instances(self, type_name: str, include_gone: bool = False) -> list[str]:
        """Ids of the instances of a type (objects, receptacles or devices), in id order."""
        out = [o.id for o in self.objects.values() if o.type == type_name and (include_gone or not o.gone)]
        out += [r.id for r in self.plan.receptacles if r.type == type_name]
        out += [d.id for d in self.plan.devices if d.type == type_name]
        return out

    def type_of(self, iid: str) -> str:
        if iid in self.objects:
            return self.objects[iid].type
        if iid in self.receptacles:
            return self.receptacles[iid].type
        return self.devices[iid].type

    def counts(self) -> dict[str, int]:
        """Number of (present) instances per object type."""
        out: dict[str, int] = {}
        for o in self.objects.values():
            if not o.gone:
                out[o.type] = out.get(o.type, 0) + 1
        return out

    def env_objects(self, domain: Domain | None = None) -> dict[str, list[str]]:
        """What a detector lists for the scene, per meta-class of the domain (default domains/alfred.gt);
        a sliceable type present also lists its "<Type>Sliced" variant."""
        if domain is None:
            from graphthink.domain import load_domain

            domain = load_domain()
        present = self._types("object") | self._types("receptacle") | self._types("device")
        return {m.name: sorted(t for t in m.members if t in present) for m in domain.metaclasses}

    def location_of(self, iid: str) -> int | None:
        """The location index of an instance (held objects: the agent's), None for a sliced-away object."""
        if iid in self.receptacles:
            return self.receptacles[iid].location
        if iid in self.devices:
            return self.devices[iid].location
        o = self.objects.get(iid)
        while o is not None:
            if o.gone:
                return None
            if o.parent is None:
                return self.floor.get(o.id, self.location)
            if o.parent in self.receptacles:
                return self.receptacles[o.parent].location
            o = self.objects.get(o.parent)
        return None

    def parent_of(self, iid: str) -> str | None:
        o = self.objects.get(iid)
        return o.parent if o is not None else None

    def ancestors(self, iid: str) -> list[str]:
        """The containers of an object, innermost first (an apple in a bowl on a counter: bowl, counter)."""
        out = []
        o = self.objects.get(iid)
        while o is not None and o.parent is not None:
            out.append(o.parent)
            o = self.objects.get(o.parent)
        return out

    def distance(self, a: int, b: int) -> int:
        return self.plan.distance[a][b]

    def receptacles_at(self, loc: int) -> list[str]:
        return self._at_loc.get(loc, [])

    def locations(self) -> list[int]:
        return sorted(self._at_loc)

    def state(self, iid: str) -> dict[str, bool]:
        """Flags of an instance: hot, cold, clean, sliced, the novel ones (broken, filled, ...), opened, on."""
        o = self.objects.get(iid)
        flags = {f: o is not None and bool(getattr(o, f)) for f in FLAGS}
        return {**flags, "opened": iid in self.opened, "on": iid in self.on}

    # ------------------------------------------------------------------ perception
    def _visible_here(self) -> list[str]:
        out: list[str] = []
        for rid in self._at_loc.get(self.location, ()):
            if rid in self.opened or not self.receptacles[rid].openable:
                self._collect(rid, out)
        for oid, loc in self.floor.items():
            if loc == self.location:
                out.append(oid)
                self._collect(oid, out)
        return out

    def _collect(self, parent: str, out: list[str]) -> None:
        for oid in self.children.get(parent, ()):
            out.append(oid)
            if oid in self.children:
                self._collect(oid, out)

    def is_visible(self, iid: str) -> bool:
        if iid in self.receptacles:
            return self.receptacles[iid].location == self.location
        if iid in self.devices:
            return self.devices[iid].location == self.location
        o = self.objects.get(iid)
        if o is None or o.gone or (o.parent is None and iid not in self.floor):
            return False
        root = iid
        for anc in self.ancestors(iid):
            r = self.receptacles.get(anc)
            if r is not None:
                return r.location == self.location and (not r.openable or anc in self.opened)
            root = anc
        return self.floor.get(root) == self.location

    def observe(self) -> Observation:
        """The agent's view: receptacles and devices here, objects on them and inside the open ones."""
        recs = tuple(self._at_loc.get(self.location, ()))
        seen = []
        rng, noise = self._noise_rng, self.noise
        for oid in self._visible_here():
            o = self.objects[oid]
            parent = o.parent
            if rng is not None and noise is not None:
                if rng.random() < noise.miss:
                    continue
                if len(recs) > 1 and rng.random() < noise.wrong_relation:
                    parent = rng.choice([r for r in recs if r != parent] or [parent])
            seen.append(Seen(oid, o.type, parent))
        closed = tuple(r for r in recs if self.receptacles[r].openable and r not in self.opened)
        return Observation(self.location, recs, tuple(self._dev_at.get(self.location, ())), closed, tuple(seen),
                           self.held)

    # ------------------------------------------------------------------ acting
    def step(self, action: Action) -> Feedback:
        """Execute one low-level action; never raises for bad input (the feedback says what went wrong)."""
        handler = _HANDLERS.get(action.name)
        if handler is None:
            fb = self._fail(action, INVALID, f"unknown action '{action.name}'")
        elif (action.receptacle is None) != (action.name != PUT):
            fb = self._fail(action, INVALID, f"{action.name} takes {2 if action.name == PUT else 1} argument(s)")
        else:
            fb = handler(self, action)
        self.steps += 1
        self.history.append(fb)
        return fb

    def _fail(self, action: Action, kind: str, message: str) -> Feedback:
        return Feedback(action, False, message, kind, 1, (), self.location)

    def _ok(self, action: Action, subject: str, message: str, cost: int = 1,
            changes: tuple[tuple[str, str], ...] = (), parent: str | None = None) -> Feedback:
        return Feedback(action, True, message, "", cost, changes, self.location, parent, subject)

    def _missing(self, action: Action, name: str, what: str = "visible here") -> Feedback:
        if self.kind(name) is None:
            return self._fail(action, HALLUCINATION, f"there is no {name} in this scene")
        return self._fail(action, NOT_VISIBLE, f"no {name} {what}")

    def _resolve_here(self, name: str, kinds: Sequence[str]) -> str | None:
        """An instance id (checked to be here) or the first instance of a type at this location."""
        if "|" in name:
            return name if self.is_visible(name) and self.kind(name) in kinds else None
        if "receptacle" in kinds:
            for rid in self._at_loc.get(self.location, ()):
                if self.receptacles[rid].type == name:
                    return rid
        if "device" in kinds:
            for did in self._dev_at.get(self.location, ()):
                if self.devices[did].type == name:
                    return did
        if "object" in kinds:
            for oid in self._visible_here():
                if self.objects[oid].type == name:
                    return oid
        return None

    def _goto(self, action: Action) -> Feedback:
        t = action.target
        if t in self.receptacles or t in self.devices or t in self.objects:
            dest = self.location_of(t)
            if dest is None:
                return self._fail(action, NOT_VISIBLE, f"{t} no longer exists")
        elif t in self._types("receptacle") or t in self._types("device"):
            t = min(self.instances(t), key=lambda i: (self.distance(self.location, self.location_of(i) or 0), i))
            dest = self.location_of(t)
        elif t in self._types("object"):
            return self._fail(action, INVALID, f"GotoLocation needs an instance id for {t}: find one first")
        else:
            return self._fail(action, HALLUCINATION, f"there is no {t} in this scene")
        assert dest is not None
        cost = self.distance(self.location, dest)
        self.location = dest
        self.facing = t
        self.nav_cost += cost
        return self._ok(action, t, f"arrived at location {dest} ({', '.join(self._at_loc.get(dest, ()))})", cost)

    def _pickup(self, action: Action) -> Feedback:
        if self.held is not None:
            return self._fail(action, PRECONDITION, f"hand is full: already holding {self.held}")
        oid = self._resolve_here(action.target, ("object",))
        if oid is None:
            if action.target in self.receptacles or action.target in self._types("receptacle") \
                    or action.target in self.devices or action.target in self._types("device"):
                return self._fail(action, AFFORDANCE, f"{action.target} cannot be picked up")
            return self._missing(action, action.target)
        o = self.objects[oid]
        parent = o.parent
        self._detach(oid)
        self.held = oid
        return self._ok(action, oid, f"picked up {oid}", parent=parent)

    def _detach(self, oid: str) -> None:
        """Take an object off its receptacle (or up from the floor)."""
        o = self.objects[oid]
        if o.parent is not None:
            del self.children[o.parent][oid]
        self.floor.pop(oid, None)
        o.parent = None

    def _put(self, action: Action) -> Feedback:
        held = self.held
        want = action.target
        if held is None or (want != held and want != self.objects[held].type):
            extra = f" (holding {held})" if held else " (hand is empty)"
            return self._fail(action, PRECONDITION, f"not holding {want}{extra}")
        r = action.receptacle
        assert r is not None
        rid = self._resolve_here(r, ("receptacle", "object"))
        if rid is None:
            if r in self.devices or r in self._types("device"):
                return self._fail(action, AFFORDANCE, f"{r} cannot hold anything")
            return self._missing(action, r, "here")
        if rid == held:
            return self._fail(action, INVALID, f"cannot put {held} into itself")
        rtype = self.type_of(rid)
        if rid in self.receptacles and self.receptacles[rid].openable and rid not in self.opened:
            return self._fail(action, PRECONDITION, f"{rid} is closed")
        o = self.objects[held]
        if not self.cls.can_contain(rtype, o.type):
            return self._fail(action, AFFORDANCE, f"{o.type} cannot be put in/on a {rtype}")
        o.parent = rid
        self.children.setdefault(rid, {})[held] = None
        self.held = None
        return self._ok(action, held, f"put {held} in/on {rid}", parent=rid)

    def _inside(self, parent: str) -> list[str]:
        out: list[str] = []
        self._collect(parent, out)
        return out

    def _apply(self, flag: str, oids: Iterable[str]) -> tuple[tuple[str, str], ...]:
        able = {"hot": self.cls.heatable, "cold": self.cls.coolable, "clean": self.cls.cleanable}[flag]
        changes = []
        for oid in oids:  # ALFRED keeps heated / cooled / cleaned objects as independent, growing sets
            o = self.objects[oid]
            if o.type in able:
                setattr(o, flag, True)
                changes.append((flag, oid))
        return tuple(changes)

    def _openable_here(self, action: Action) -> str | Feedback:
        rid = self._resolve_here(action.target, ("receptacle", "object", "device"))
        if rid is None:
            return self._missing(action, action.target, "here")
        if rid not in self.receptacles or not self.receptacles[rid].openable:
            return self._fail(action, AFFORDANCE, f"a {self.type_of(rid)} cannot be opened or closed")
        return rid

    def _open(self, action: Action) -> Feedback:
        rid = self._openable_here(action)
        if isinstance(rid, Feedback):
            return rid
        if rid in self.opened:
            return self._fail(action, PRECONDITION, f"{rid} is already open")
        self.opened.add(rid)
        self.on.discard(rid)  # opening a running microwave stops it
        return self._ok(action, rid, f"opened {rid}")

    def _close(self, action: Action) -> Feedback:
        rid = self._openable_here(action)
        if isinstance(rid, Feedback):
            return rid
        if rid not in self.opened:
            return self._fail(action, PRECONDITION, f"{rid} is already closed")
        self.opened.discard(rid)
        changes = self._apply("cold", self._inside(rid)) if self.receptacles[rid].type == "Fridge" else ()
        return self._ok(action, rid, f"closed {rid}", changes=changes)

    def _toggleable_here(self, action: Action) -> str | Feedback:
        did = self._resolve_here(action.target, ("device", "receptacle", "object"))
        if did is None:
            return self._missing(action, action.target, "here")
        if did not in self.devices and self.type_of(did) != "Microwave":
            return self._fail(action, AFFORDANCE, f"a {self.type_of(did)} cannot be switched on or off")
        return did

    def _toggle_on(self, action: Action) -> Feedback:
        did = self._toggleable_here(action)
        if isinstance(did, Feedback):
            return did
        if did in self.on:
            return self._fail(action, PRECONDITION, f"{did} is already on")
        if did in self.receptacles and did in self.opened:
            return self._fail(action, PRECONDITION, f"{did} is open: close it before switching it on")
        self.on.add(did)
        changes: tuple[tuple[str, str], ...] = ()
        dtype = self.type_of(did)
        if dtype == "Microwave":
            changes = self._apply("hot", self._inside(did))
        elif dtype == "Faucet":
            basins = [r for r in self._at_loc.get(self.location, ()) if self.receptacles[r].type in BASINS]
            changes = self._apply("clean", [o for b in basins for o in self._inside(b)])
        return self._ok(action, did, f"switched on {did}", changes=changes)

    def _toggle_off(self, action: Action) -> Feedback:
        did = self._toggleable_here(action)
        if isinstance(did, Feedback):
            return did
        if did not in self.on:
            return self._fail(action, PRECONDITION, f"{did} is already off")
        self.on.discard(did)
        return self._ok(action, did, f"switched off {did}")

    def _slice(self, action: Action) -> Feedback:
        if self.held is None or self.objects[self.held].type not in KNIVES:
            return self._fail(action, PRECONDITION, "not holding a knife")
        oid = self._resolve_here(action.target, ("object",))
        if oid is None:
            if self.kind(action.target) in ("receptacle", "device"):
                return self._fail(action, AFFORDANCE, f"a {action.target} cannot be sliced")
            return self._missing(action, action.target)
        o = self.objects[oid]
        if o.type not in self.cls.sliceable:
            return self._fail(action, AFFORDANCE, f"a {o.type} cannot be sliced")
        parent = o.parent
        floor = self.floor.get(oid)
        self._detach(oid)
        o.gone = o.sliced = True
        stype = o.type + "Sliced"
        start = sum(1 for x in self.objects.values() if x.type == stype)
        made = []
        for k in range(start + 1, start + 1 + SLICES_PER_OBJECT):
            s = self._add(f"{stype}|{k}", stype, parent)
            for f in ("hot", "cold", "clean", "dirty", "cooked"):
                setattr(s, f, getattr(o, f))
            if floor is not None:
                self.floor[s.id] = floor
            made.append(s.id)
        return self._ok(action, oid, f"sliced {oid} into {', '.join(made)}",
                        changes=(("sliced", oid), *(("created", m) for m in made)), parent=parent)

    # ------------------------------------------------------------------ AI2-THOR interactions (alfred_novel.gt)
    def _held_or_visible(self, action: Action, prop: str | None, verb: str, held_only: bool = False
                         ) -> str | Feedback:
        """The instance an action is about: the held one of that type (or id), else (unless `held_only`) one in
        view; checked against AI2-THOR's property `prop` (None: anything pickupable or movable)."""
        t, held = action.target, self.held
        if held is not None and t in (held, self.objects[held].type):
            oid: str | None = held
        elif held_only:
            extra = f" (holding {held})" if held else " (hand is empty)"
            return self._fail(action, PRECONDITION, f"not holding {t}{extra}")
        else:
            oid = self._resolve_here(t, ("object",))
        if oid is None:
            if self.kind(t) in ("receptacle", "device"):
                return self._fail(action, AFFORDANCE, f"a {t} cannot be {verb}")
            return self._missing(action, t)
        otype = self.objects[oid].type
        able = THOR_PROPERTIES[prop] if prop else (self.cls.pickupable | self.cls.movable)
        if otype not in able:
            return self._fail(action, AFFORDANCE, f"a {otype} cannot be {verb}")
        return oid

    def _set(self, action: Action, oid: str, message: str, flag: str, **also: bool) -> Feedback:
        o = self.objects[oid]
        setattr(o, flag, True)
        for f, v in also.items():
            setattr(o, f, v)
        return self._ok(action, oid, message, changes=((flag, oid),))

    def _here_types(self) -> set[str]:
        return ({self.receptacles[r].type for r in self._at_loc.get(self.location, ())}
                | {self.devices[d].type for d in self._dev_at.get(self.location, ())})

    def _break(self, action: Action) -> Feedback:
        oid = self._held_or_visible(action, "breakable", "broken")
        if isinstance(oid, Feedback):
            return oid
        if self.objects[oid].broken:
            return self._fail(action, PRECONDITION, f"{oid} is already broken")
        return self._set(action, oid, f"broke {oid}", "broken")

    def _fill(self, action: Action) -> Feedback:
        oid = self._held_or_visible(action, "canFillWithLiquid", "filled with liquid", held_only=True)
        if isinstance(oid, Feedback):
            return oid
        if not self._here_types() & set(WATER_SOURCES):
            return self._fail(action, PRECONDITION, f"no water here to fill {oid} ({', '.join(WATER_SOURCES)})")
        return self._set(action, oid, f"filled {oid} with water", "filled")

    def _empty(self, action: Action) -> Feedback:
        oid = self._held_or_visible(action, "canFillWithLiquid", "emptied", held_only=True)
        if isinstance(oid, Feedback):
            return oid
        if not self.objects[oid].filled:
            return self._fail(action, PRECONDITION, f"{oid} is not filled")
        return self._set(action, oid, f"poured the liquid out of {oid}", "emptied", filled=False)

    def _release(self, oid: str, into: str | None) -> str:
        """Let go of the held object: into receptacle `into`, else onto the floor here; says where it went."""
        self.held = None
        if into is not None:
            self.objects[oid].parent = into
            self.children.setdefault(into, {})[oid] = None
            return into
        self.floor[oid] = self.location
        return "the floor"

    def _throw(self, action: Action) -> Feedback:
        oid = self._held_or_visible(action, None, "thrown", held_only=True)
        if isinstance(oid, Feedback):
            return oid
        r = self.facing if self.facing in self.receptacles else None
        if r is not None and (self.receptacles[r].location != self.location
                              or (self.receptacles[r].openable and r not in self.opened)
                              or not self.cls.can_contain(self.receptacles[r].type, self.objects[oid].type)):
            r = None
        self.objects[oid].thrown = True
        where = self._release(oid, r)
        return self._ok(action, oid, f"threw {oid}: it landed in/on {where}", changes=(("thrown", oid),), parent=r)

    def _dirty(self, action: Action) -> Feedback:
        oid = self._held_or_visible(action, "dirtyable", "made dirty")
        if isinstance(oid, Feedback):
            return oid
        return self._set(action, oid, f"made {oid} dirty", "dirty", clean=False)

    def _cook(self, action: Action) -> Feedback:
        oid = self._held_or_visible(action, "cookable", "cooked", held_only=True)
        if isinstance(oid, Feedback):
            return oid
        if not self._here_types() & set(HEAT_SOURCES):
            return self._fail(action, PRECONDITION, f"nothing here to cook {oid} on ({', '.join(HEAT_SOURCES)})")
        return self._set(action, oid, f"cooked {oid}", "cooked")

    def _use_up(self, action: Action) -> Feedback:
        oid = self._held_or_visible(action, "canBeUsedUp", "used up", held_only=True)
        if isinstance(oid, Feedback):
            return oid
        if self.objects[oid].used_up:
            return self._fail(action, PRECONDITION, f"{oid} is already used up")
        return self._set(action, oid, f"used up {oid}", "used_up")

    def _drop(self, action: Action) -> Feedback:
        oid = self._held_or_visible(action, None, "dropped", held_only=True)
        if isinstance(oid, Feedback):
            return oid
        self.objects[oid].dropped = True
        self._release(oid, None)
        return self._ok(action, oid, f"dropped {oid} on the floor", changes=(("dropped", oid),))

    def _push(self, action: Action) -> Feedback:
        t, held = action.target, self.held
        oid = self._resolve_here(t, ("object",))
        if oid is None:
            if held is not None and t in (held, self.objects[held].type):
                return self._fail(action, PRECONDITION, f"cannot push {held} while holding it")
            if self.kind(t) in ("receptacle", "device"):
                return self._fail(action, AFFORDANCE, f"a {t} cannot be pushed")
            return self._missing(action, t)
        return self._set(action, oid, f"pushed {oid}", "pushed")

    # ------------------------------------------------------------------ goals
    def check_goal(self, task: TaskType, args: Mapping[str, str]) -> GoalReport:
        """Check a task type's goal at instance level. `args` binds its parameters to types (or instance ids);
        a parameter with a default may be omitted. Every literal must hold for one consistent assignment of
        instances (hot(o), in(o, r): the same o); `in(o, r) * 2` needs two distinct o in the same r."""
        values = {p.name: args.get(p.name, p.default or "") for p in task.params}
        return check_literals(self, task.goal, values)

    def check_literals(self, goal: Sequence[Literal], values: Mapping[str, str]) -> GoalReport:
        """`check_goal` for any list of goal literals (e.g. the parts of a composed long-horizon task)."""
        return check_literals(self, goal, values)


_HANDLERS = {GOTO: AlfredWorld._goto, PICKUP: AlfredWorld._pickup, PUT: AlfredWorld._put, OPEN: AlfredWorld._open,
             CLOSE: AlfredWorld._close, TOGGLE_ON: AlfredWorld._toggle_on, TOGGLE_OFF: AlfredWorld._toggle_off,
             SLICE: AlfredWorld._slice, BREAK: AlfredWorld._break, FILL: AlfredWorld._fill,
             EMPTY: AlfredWorld._empty, THROW: AlfredWorld._throw, DIRTY: AlfredWorld._dirty, COOK: AlfredWorld._cook,
             USE_UP: AlfredWorld._use_up, DROP: AlfredWorld._drop, PUSH: AlfredWorld._push}
