"""Instance-level goal checking: bind a task's goal literals to instances of the world, best assignment first.

A goal names types (`hot(o), in(o, r)` with o=Potato, r=CounterTop); it holds when one assignment of
instances satisfies every literal (the same potato hot and on the counter). A literal `in(o, r) * 2` counts
as two conditions, satisfied by two distinct instances of o in the same instance of r.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from graphthink.envs.alfred.types import ConditionResult, GoalReport
from gtdomain.ir import Literal, Term

if TYPE_CHECKING:
    from graphthink.envs.alfred.world import AlfredWorld

MAX_ASSIGNMENTS = 50_000
_FLAGS = frozenset({"hot", "cold", "clean", "sliced", "broken", "filled", "emptied", "thrown", "dirty", "cooked",
                    "used_up", "dropped", "pushed"})  # object flags of world._Obj


def _slot(term: Term, values: Mapping[str, str]) -> str:
    return term.ground(dict(values))


def holds(world: AlfredWorld, predicate: str, args: Sequence[str]) -> bool:
    """One ground atom over instance ids."""
    if predicate == "hand_empty":
        return world.held is None
    if predicate == "in":
        return args[1] in world.ancestors(args[0])
    if predicate == "holding":
        return world.held == args[0]
    if predicate in _FLAGS:
        o = world.objects.get(args[0])
        return o is not None and getattr(o, predicate)
    if predicate == "is_on":
        return args[0] in world.on
    if predicate == "opened":
        return args[0] in world.opened
    if predicate == "at":
        return world.location_of(args[0]) == world.location
    if predicate == "exists":
        o = world.objects.get(args[0])
        return (o is None and args[0] in world.receptacles) or (o is not None and not o.gone)
    return False


def check_literals(world: AlfredWorld, goal: Sequence[Literal], values: Mapping[str, str]) -> GoalReport:
    slots: dict[str, list[str]] = {}
    enumerated: list[str] = []
    for lit in goal:
        for i, term in enumerate(lit.args):
            s = _slot(term, values)
            if s not in slots:
                slots[s] = [s] if "|" in s else world.instances(s, include_gone=True)
            if (lit.count == 1 or i > 0) and s not in enumerated:
                enumerated.append(s)
    best: tuple[int, list[ConditionResult], dict[str, str]] | None = None
    total = sum(lit.count for lit in goal)
    for n, combo in enumerate(itertools.product(*(slots[s] or [""] for s in enumerated))):
        if n >= MAX_ASSIGNMENTS:
            break
        assign = dict(zip(enumerated, combo, strict=True))
        results, score = _evaluate(world, goal, values, slots, assign)
        if best is None or score > best[0]:
            best = (score, results, assign)
            if score == total:
                break
    if best is None:
        results, _ = _evaluate(world, goal, values, slots, {})
        return GoalReport(tuple(results))
    return GoalReport(tuple(best[1]), {k: v for k, v in best[2].items() if v})


def _evaluate(world: AlfredWorld, goal: Sequence[Literal], values: Mapping[str, str], slots: dict[str, list[str]],
              assign: dict[str, str]) -> tuple[list[ConditionResult], int]:
    results: list[ConditionResult] = []
    score = 0
    for lit in goal:
        names = [_slot(t, values) for t in lit.args]
        text = (("" if lit.positive else "not ") + lit.predicate
                + (f"({', '.join(names)})" if names else "") + (f" * {lit.count}" if lit.count > 1 else ""))
        if lit.count > 1 and names:
            rest = [assign.get(s, "") for s in names[1:]]
            good = [x for x in slots[names[0]] if holds(world, lit.predicate, [x, *rest]) == lit.positive]
            for k in range(lit.count):
                ok = k < len(good)
                results.append(ConditionResult(f"{text} [{k + 1}]", ok, (good[k], *rest) if ok else tuple(rest)))
                score += ok
            continue
        inst = [assign.get(s, "") for s in names]
        ok = (all(inst) or not names) and holds(world, lit.predicate, inst) == lit.positive
        results.append(ConditionResult(text, bool(ok), tuple(inst)))
        score += bool(ok)
    return results, score
