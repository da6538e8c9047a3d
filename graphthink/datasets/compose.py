"""Composed training tasks: one to three of ALFRED's 7 task types in one scene, joined in one instruction.

Training data for long-horizon skill that stays inside ALFRED's own task types (paper 4.3 keeps the long set
unseen): each part is sampled as the `train` split samples it, the parts bind distinct objects, their GT plans
are concatenated and the whole plan must reach every part's goal in the type-level semantics and in the world.
A part may be a *chain* of two of the types on one object: an object placed (or cleaned, heated, cooled and
placed) in a portable container, then that container moved to a receptacle, said as two clauses ("Heat an egg
and put it in a bowl, then take the bowl to the dining table.") or, with `fuse`, as one ("Bring a warm egg in a
bowl to the dining table."). With `double`, a treated object gets two treatments (cleaned and heated, or cleaned
and cooled: "Rinse an apple and warm it up, then set it on the plate."). With `slice`, a clause whose object is a
slice says the slicing ("Cut a potato into slices, heat one of them and put it on the plate."), where the 7
types' phrasings only name the slice. GT plans are searched for the joint goal. The joins and phrasings are our
own, not the long-horizon set's templates.
"""

from __future__ import annotations

import random
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from tqdm import tqdm

from graphthink.datasets.generators import ALFRED, ALFRED_TYPES, Stats, _rng, split_floor_plans
from graphthink.datasets.rows import Row
from graphthink.datasets.scene import scene
from graphthink.datasets.tasks import TaskInstance, _base, draw_tools, gt_plan, plan_for_goal, sample_args
from graphthink.datasets.text import article, render, words
from graphthink.datasets.world_check import run_in_semantics, world_supports
from graphthink.domain import resource
from graphthink.envs.alfred import AlfredWorld
from graphthink.executor import Executor
from graphthink.plan import Step

COMPOSED_TYPE = "composed"
JOINS_TWO = ("{0}, then {1}.", "{0}. After that, {1}.", "{0}. Also, {1}.", "{0}, and then {1}.")
JOINS_THREE = ("{0}, then {1}, and finally {2}.", "{0}. Next, {1}. Last, {2}.", "{0}, {1}, and then {2}.")
# Our own phrasings of the 7 types (beside each task's `say` templates in alfred.gt), drawn for half the parts:
# more ways to say one task, so that a planner trained on them reads instructions it has not seen verbatim.
PARAPHRASES: dict[str, tuple[str, ...]] = {
    "pick_and_place_simple": ("Bring {a o} to {the r}.", "Take {a o} over to {the r}.", "Set {a o} on {the r}.",
                              "Drop {a o} in {the r}."),
    "pick_two_obj_and_place": ("Bring two {o}s to {the r}.", "Set two {o}s on {the r}.",
                               "Put a couple of {o}s in {the r}."),
    "look_at_obj_in_light": ("Hold {a o} under {the s}.", "Inspect {a o} by the light of {the s}.",
                             "Take {a o} and switch on {the s}."),
    "pick_clean_then_place_in_recep": ("Put a washed {o} on {the r}.", "Clean {a o} and bring it to {the r}.",
                                       "Put a rinsed {o} in {the r}.", "Set a cleaned {o} on {the r}."),
    "pick_heat_then_place_in_recep": ("Put a heated {o} in {the r}.", "Cook {a o} and set it on {the r}.",
                                      "Bring a warm {o} to {the r}.", "Set a hot {o} on {the r}."),
    "pick_cool_then_place_in_recep": ("Put a chilled {o} in {the r}.", "Cool {a o} and bring it to {the r}.",
                                      "Set a cooled {o} on {the r}.", "Bring a cold {o} to {the r}."),
    "pick_and_place_with_movable_recep": ("Put {a m} with {a o} in it on {the r}.",
                                          "Place {a o} in {a m}, then set the {m} on {the r}.",
                                          "Bring {a o} in {a m} to {the r}.",
                                          "Put {a o} into {a m} and move the {m} to {the r}."),
}
# Chains: the first part's receptacle is a portable container, which the second part moves.
CHAIN_FIRST = ("pick_and_place_simple", "pick_clean_then_place_in_recep", "pick_heat_then_place_in_recep",
               "pick_cool_then_place_in_recep")
CHAIN_MOVE = "pick_and_place_with_movable_recep"
CHAIN_THEN = ("take the {m} to {the r}", "carry the {m} over to {the r}", "set the {m} on {the r}",
              "move the {m} to {the r}", "put the {m} in {the r}", "bring the {m} to {the r}")
CHAIN_JOINS = ("{0}, then {1}.", "{0} and {1}.", "{0}; then {1}.", "{0}, and after that {1}.")
# Two treatments of one object: the pairs whose goals can hold together (hot and cold exclude each other).
CLEAN, HEAT, COOL = ("pick_clean_then_place_in_recep", "pick_heat_then_place_in_recep",
                     "pick_cool_then_place_in_recep")
DOUBLE_PAIRS = ((CLEAN, HEAT), (CLEAN, COOL))
# Our words for a treatment: the verb that does it, the adjectives of its result (one clause each).
VERBS = {CLEAN: ("rinse", "wash", "clean"), HEAT: ("heat", "warm up", "cook"), COOL: ("chill", "cool")}
ADJECTIVES = {CLEAN: ("rinsed", "washed", "clean"), HEAT: ("heated", "warm", "hot"), COOL: ("chilled", "cold",
                                                                                           "cooled")}
DOUBLE_SAY = ("{V1} {a o} and {v2} it, then set it on {the r}.", "Bring {a o} to {the r} once you {v1} and {v2} it.",
              "{V1} {a o}, {v2} it and put it in {the r}.", "Set {a adj} {o} on {the r}.")
# One clause for a chain: `{adj}` is the treated object's adjectives ("" for a plain placement).
FUSED_SAY = ("Bring {a adj} {o} in {a m} to {the r}.", "Set {a m} with {a adj} {o} in it on {the r}.",
             "Take {a m} that has {a adj} {o} in it to {the r}.", "Move {a adj} {o} to {the r} inside {a m}.",
             "Carry {a adj} {o} over to {the r} in {a m}.")
# A clause that says the slicing of a slice's whole object `{a w}` ("Cut a potato ..."), by what the clause does
# with the slice: placed, treated (`{verbs}`: "rinse and heat"), put in a container that is then moved, two slices.
SLICE_SAY: dict[str, tuple[str, ...]] = {
    "place": ("Cut {a w} into slices and put one on {the r}.", "Slice up {a w} with a knife, then set a slice of it "
              "on {the r}.", "Use a knife on {a w} and bring one of the slices to {the r}."),
    "treat": ("Cut {a w} into slices, {verbs} one of them and put it on {the r}.",
              "Slice up {a w}; take a slice, {verbs} it and bring it to {the r}.",
              "Use a knife on {a w}, then {verbs} a slice of it and set it in {the r}."),
    "chain": ("Cut {a w} into slices; {verbs} one, put it in {a m} and move the {m} to {the r}.",
              "Slice up {a w}, {verbs} a slice of it, then bring it in {a m} to {the r}.",
              "Use a knife on {a w}; {verbs} a slice, set it in {a m} and take the {m} to {the r}."),
    "chain_plain": ("Cut {a w} into slices; put one in {a m} and move the {m} to {the r}.",
                    "Slice up {a w}, then bring a slice of it in {a m} to {the r}."),
    "two": ("Cut {a w} into slices and put two of them on {the r}.", "Slice up {a w}; bring two slices to {the r}."),
}
# Several slices' wholes cut first, in one knife session; then the clauses, which name the slices.
SLICE_FIRST_SAY = ("First cut up {wholes}. Then {rest}", "Start by slicing {wholes} with a knife; then {rest}",
                   "Cut {wholes} into slices first. After that, {rest}")
SEED_BASE = 6_000_000
LAST_ONLY = ("look_at_obj_in_light",)  # ends holding the object: nothing can be picked up after it
# What a clause does with its object, for SLICE_SAY (look_at_obj_in_light keeps its own phrasing).
SLICE_KIND = {"pick_and_place_simple": "place", "pick_clean_then_place_in_recep": "treat",
              "pick_heat_then_place_in_recep": "treat", "pick_cool_then_place_in_recep": "treat",
              "pick_two_obj_and_place": "two", "pick_and_place_with_movable_recep": "chain"}


def join_instructions(parts: Sequence[str], rng: random.Random) -> str:
    """One instruction from the parts' own: the first keeps its capital, the others start lower-case."""
    clauses = [p.strip().rstrip(".") for p in parts]
    clauses = [c if i == 0 else c[:1].lower() + c[1:] for i, c in enumerate(clauses)]
    return rng.choice(JOINS_TWO if len(parts) == 2 else JOINS_THREE).format(*clauses)


@dataclass(frozen=True)
class Unit:
    """One clause of a composed instruction: one task, or a chain of two on one object."""

    parts: tuple[TaskInstance, ...]
    plan: tuple[Step, ...]
    text: str


def _objects(inst: TaskInstance) -> set[str]:
    return {v for p, v in inst.args.items() if "obj" in next(q.classes for q in inst.task.params if q.name == p)}


def _say(inst: TaskInstance, rng: random.Random, paraphrase: float) -> str:
    if paraphrase and rng.random() < paraphrase:
        return render(rng.choice(PARAPHRASES[inst.task.name]), inst.args)
    return inst.instruction(rng)


def single_unit(name: str, sc, counts, rng: random.Random, taken: set[str], stats: Stats,
                paraphrase: float, slice_say: float = 0.0) -> Unit | None:
    task = sc.domain.task_by_name[name]
    args = sample_args(task, sc, counts, rng)
    if args is None or any(_base(sc, v) in taken for v in _objects(TaskInstance(task, args))):
        stats.reject("no feasible distinct objects")
        return None
    inst = TaskInstance(task, args)
    plan = gt_plan(inst, sc)
    if plan is None:
        stats.reject("no plan")
        return None
    kind = SLICE_KIND.get(name)
    said = _say_slice(sc, kind, (name,), inst.args, rng, slice_say) if kind else None
    return Unit((inst,), tuple(plan), said or _say(inst, rng, paraphrase))


def _treatable(sc, names: Sequence[str]) -> set[str]:
    """Objects of the scene that every task in `names` can take as its object."""
    sets = [{n for c in sc.domain.task_by_name[t].params[0].classes for n in sc.env_objects.get(c, ())}
            for t in names]
    return set.intersection(*sets)


def _treatments(rng: random.Random, double: float, single: Sequence[str]) -> tuple[str, ...]:
    """The task types said of one object: a DOUBLE_PAIRS pair with probability `double`, else one of `single`."""
    if double and rng.random() < double:
        return rng.choice(DOUBLE_PAIRS)
    return (rng.choice(single),)


def _adjectives(rng: random.Random, treatments: Sequence[str]) -> str:
    said = [rng.choice(ADJECTIVES[t]) for t in treatments if t in ADJECTIVES]
    return ", ".join(said)


def _with_adjective(template: str, adjective: str) -> str:
    """`{a adj} {o}` -> "a heated, rinsed {o}" (render fixes the article), or `{a o}` without an adjective."""
    return template.replace("{a adj} {o}", f"a {adjective} {{o}}" if adjective else "{a o}")


def _verb_it(verb: str) -> str:
    """The verb with `it` as its object: "heat it", a phrasal verb split around it ("warm it up")."""
    head, _, particle = verb.partition(" ")
    return f"{head} it {particle}" if particle else f"{verb} it"


def _say_double(pair: Sequence[str], args: dict[str, str], rng: random.Random) -> str:
    v1, v2 = (rng.choice(VERBS[t]) for t in pair)
    template = (rng.choice(DOUBLE_SAY).replace("{V1}", v1.capitalize()).replace("{v1}", v1)
                .replace("{v2} it", _verb_it(v2)))
    return render(_with_adjective(template, _adjectives(rng, pair)), args)


def _whole(sc, name: str) -> str | None:
    """`PotatoSliced` -> `Potato` (the object that is sliced), None for an object that is not a slice."""
    base = _base(sc, name)
    return base if base != name else None


def _say_slice(sc, kind: str, treatments: Sequence[str], args: dict[str, str], rng: random.Random,
               slice_say: float) -> str | None:
    """A SLICE_SAY clause with probability `slice_say` when the clause's object is a slice, else None (no draw
    when `slice_say` is 0, so files without it stay as they were)."""
    whole = _whole(sc, args["o"])
    if not slice_say or whole is None or rng.random() >= slice_say:
        return None
    verbs = " and ".join(rng.choice(VERBS[t]) for t in treatments if t in VERBS)
    if kind == "chain" and not verbs:
        kind = "chain_plain"
    template = rng.choice(SLICE_SAY[kind]).replace("{verbs}", verbs)
    return render(template, {**args, "w": whole})


def _slicing(plan: Sequence[Step]) -> tuple[int, int] | None:
    """The span [i, j) of the plan's knife session: `PickupObject(k)`, `SliceObject(_, k)`..., `PutObject(k, _)`."""
    for i, step in enumerate(plan):
        if step.action == "SliceObject" and i > 0 and plan[i - 1] == Step("PickupObject", (step.args[1],)):
            j = i
            while j < len(plan) and plan[j].action == "SliceObject" and plan[j].args[1:] == step.args[1:]:
                j += 1
            if j < len(plan) and plan[j].action == "PutObject" and plan[j].args[0] == step.args[1]:
                return i - 1, j + 1
    return None


def slice_first(units: Sequence[Unit], rng: random.Random) -> tuple[list[Step], str] | None:
    """The units' plan with every knife session merged into the first one, moved to the front, and the lead
    clause that says it ("First cut up a potato and an apple. Then ..."); None with fewer than two sessions."""
    spans = [_slicing(u.plan) for u in units]
    sliced = [(u, sp) for u, sp in zip(units, spans, strict=True) if sp is not None]
    if len(sliced) < 2:
        return None
    (first, (i, j)) = sliced[0]
    knife = first.plan[i].args[0]
    cuts = [Step("SliceObject", (s.args[0], knife)) for u, (a, b) in sliced for s in u.plan[a + 1:b - 1]]
    rest = [s for u, sp in zip(units, spans, strict=True) for k, s in enumerate(u.plan)
            if sp is None or not sp[0] <= k < sp[1]]
    steps = [first.plan[i], *cuts, first.plan[j - 1], *rest]
    wholes = [c.args[0] for c in cuts]
    named = [article(words(w)) for w in wholes]
    said = ", ".join(named[:-1]) + " and " + named[-1]
    return steps, rng.choice(SLICE_FIRST_SAY).replace("{wholes}", said)


def _unit(sc, parts: Sequence[TaskInstance], stats: Stats) -> tuple[Step, ...] | None:
    plan = plan_for_goal(tuple(dict.fromkeys(g for inst in parts for g in inst.goal())), sc)
    if plan is None:
        stats.reject("no plan")
    return None if plan is None else tuple(plan)


def _sample_fresh(task, sc, counts, rng: random.Random, objects: set[str], taken: set[str]
                  ) -> dict[str, str] | None:
    """Arguments for `task` whose object is one of `objects` and that bind nothing in `taken` (8 tries)."""
    for _ in range(8):
        args = sample_args(task, sc, counts, rng)
        if args is not None and args["o"] in objects and not {_base(sc, v) for v in args.values()} & taken:
            return args
    return None


def double_unit(sc, counts, rng: random.Random, taken: set[str], stats: Stats, slice_say: float = 0.0
                ) -> Unit | None:
    """Two treatments (DOUBLE_PAIRS) of one object, then the object placed: one clause."""
    pair = rng.choice(DOUBLE_PAIRS)
    second = sc.domain.task_by_name[pair[1]]
    both = _treatable(sc, pair)
    args = _sample_fresh(second, sc, counts, rng, both, taken)
    if args is None:
        stats.reject("no feasible double treatment")
        return None
    parts = tuple(TaskInstance(sc.domain.task_by_name[t], args) for t in pair)
    plan = _unit(sc, parts, stats)
    if plan is None:
        return None
    return Unit(parts, plan, _say_slice(sc, "treat", pair, args, rng, slice_say) or _say_double(pair, args, rng))


def chain_unit(sc, counts, rng: random.Random, taken: set[str], stats: Stats, paraphrase: float,
               fuse: float = 0.0, double: float = 0.0, slice_say: float = 0.0) -> Unit | None:
    """A CHAIN_FIRST task (or, with probability `double`, two treatments) whose receptacle is a container, then
    that container moved (the movable type); said in one clause with probability `fuse`, else in two (a slice's
    chain says its slicing with probability `slice_say`, before `fuse` is drawn)."""
    treatments = _treatments(rng, double, CHAIN_FIRST)
    move = sc.domain.task_by_name[CHAIN_MOVE]
    treatable = _treatable(sc, treatments)
    args = _sample_fresh(move, sc, counts, rng, treatable, taken)
    if args is None:
        stats.reject("no feasible chain")
        return None
    heads = tuple(TaskInstance(sc.domain.task_by_name[t], {"o": args["o"], "r": args["m"]}) for t in treatments)
    tail = TaskInstance(move, args)
    plan = _unit(sc, (*heads, tail), stats)
    if plan is None:
        return None
    sliced = _say_slice(sc, "chain", treatments, args, rng, slice_say)
    if sliced is not None:
        text = sliced
    elif fuse and rng.random() < fuse:
        text = render(_with_adjective(rng.choice(FUSED_SAY), _adjectives(rng, treatments)), args)
    else:
        said = _say_double(treatments, {"o": args["o"], "r": args["m"]}, rng) if len(heads) == 2 \
            else _say(heads[0], rng, paraphrase)
        then = render(rng.choice(CHAIN_THEN), args)
        text = rng.choice(CHAIN_JOINS).format(said.rstrip("."), then[:1].lower() + then[1:])
    return Unit((*heads, tail), plan, text)


def compose_row(floor_plan: str, seed: int, k: int, rid: str, rng: random.Random, stats: Stats,
                paraphrase: float = 0.5, chain: float = 0.0, fuse: float = 0.0, double: float = 0.0,
                slice_say: float = 0.0, cut_first: float = 0.0, tools: bool = True) -> Row | None:
    """One composed row of `k` clauses in `floor_plan` (each a chain with probability `chain`; a treated
    single clause gets two treatments with probability `double`; with `tools`, the row's plans use one of the
    scene's tools drawn for it), or None (reason counted) when it cannot be built."""
    sc = scene(str(resource(ALFRED)), floor_plan)
    if tools:
        sc = draw_tools(sc, _rng("tools", floor_plan, seed))
    world = AlfredWorld.from_floor_plan(floor_plan, seed)
    counts = world.counts()
    types = rng.sample(ALFRED_TYPES, k)
    types.sort(key=lambda t: t in LAST_ONLY)
    if sum(t in LAST_ONLY for t in types) > 1:
        stats.reject("two parts end holding an object")
        return None
    units: list[Unit] = []
    taken: set[str] = set()
    hoist = bool(cut_first) and rng.random() < cut_first
    if hoist:  # the lead clause says the slicing: the clauses name the slices
        slice_say = 0.0
    for name in types:
        if name not in LAST_ONLY and chain and rng.random() < chain:
            unit = chain_unit(sc, counts, rng, taken, stats, paraphrase, fuse, double, slice_say)
        elif name in (CLEAN, HEAT, COOL) and double and rng.random() < double:
            unit = double_unit(sc, counts, rng, taken, stats, slice_say)
        else:
            unit = single_unit(name, sc, counts, rng, taken, stats, paraphrase, slice_say)
        if unit is None:
            return None
        taken |= {_base(sc, v) for inst in unit.parts for v in _objects(inst)}
        taken |= {_base(sc, inst.args["m"]) for inst in unit.parts if inst.task.name == CHAIN_MOVE}
        units.append(unit)
    parts = [inst for u in units for inst in u.parts]
    steps = [s for u in units for s in u.plan]
    lead = slice_first(units, rng) if hoist else None
    if lead is not None:
        steps = lead[0]
    goal = tuple(dict.fromkeys(g for inst in parts for g in inst.goal()))
    if not run_in_semantics(sc.domain, sc.env_objects, steps, goal).success:
        stats.reject("semantics")
        return None
    if not world_supports(sc.domain, steps):
        stats.reject("world: unsupported actions")
        return None
    res = Executor(world, sc.domain).run_plan(steps)
    if not res.success or not all(world.check_goal(i.task, i.args).success for i in parts):
        stats.reject("world: goal not reached")
        return None
    stats.kept += 1
    said = [u.text for u in units]
    instruction = said[0] if len(said) == 1 else join_instructions(said, rng)
    if lead is not None:
        instruction = lead[1].replace("{rest}", instruction[:1].lower() + instruction[1:])
    critical = list(dict.fromkeys(s.text() for u in units for inst in u.parts for s in inst.critical(list(u.plan))
                                  if s in u.plan or "_" in s.args))
    return Row(id=rid, domain=ALFRED, task_type=COMPOSED_TYPE, floor_plan=floor_plan, seed=seed,
               instruction=instruction, env_objects=sc.env_objects, gt_plan=[s.text() for s in steps],
               critical=critical, goal=[g.to_json() for g in goal], horizon=len(steps),
               task_args={f"{j}.{p}": v for j, inst in enumerate(parts) for p, v in inst.args.items()})


def generate_composed(n: int, seed: int = 0, parts: tuple[int, ...] = (1, 2, 2, 3), progress: bool = True,
                      stats: Stats | None = None, max_tries: int = 40, paraphrase: float = 0.5,
                      chain: float = 0.0, fuse: float = 0.0, double: float = 0.0,
                      slice_say: float = 0.0, cut_first: float = 0.0, tools: bool = True) -> Iterator[Row]:
    """`n` rows on the train scenes with `parts` clauses in turn; each part is said in our own phrasing with
    probability `paraphrase`, else with its task's templates, each clause is a chain with probability `chain`
    (said in one clause with probability `fuse`), and a treated object gets two treatments with probability
    `double`; a clause whose object is a slice says the slicing with probability `slice_say`, and with
    probability `cut_first` a row with two or more slices cuts them all first, said in a lead clause (`slice_say`
    is then off for the row); with `tools` each row's plans use one of the scene's tools (knives) drawn for it,
    else always the search's first; raises when fewer can be built."""
    stats = stats if stats is not None else Stats()
    rng = _rng("compose", seed)
    plans = split_floor_plans("train")
    seen: set[tuple] = set()
    produced = 0
    bar = tqdm(total=n, desc="dataset composed", unit="task", disable=not progress)
    for i in range(n * max_tries):
        if produced >= n:
            break
        row = compose_row(rng.choice(plans), SEED_BASE + seed * 100_000 + i, parts[produced % len(parts)],
                          f"composed-{produced:05d}", rng, stats, paraphrase, chain, fuse, double, slice_say,
                          cut_first, tools)
        if row is None:
            continue
        key = (row.floor_plan, tuple(row.gt_plan))
        if key in seen:
            stats.reject("duplicate")
            continue
        seen.add(key)
        produced += 1
        bar.update(1)
        yield row
    bar.close()
    if produced < n:
        raise RuntimeError(f"dataset composed: only {produced} of {n} tasks could be built "
                           f"(rejections: {stats.rejected})")
