"""Execute a high-level plan in VirtualHome and report success, executability and the first error.

Errors follow the Embodied Agent Interface taxonomy: grammar errors (parsing, hallucination, argument_count)
before execution; runtime errors from the simulator (wrong_order, missing_step, affordance, additional_step).
As in EAI, an additional step (the action's effect already holds: grabbing what is held, opening what is open)
is counted but does not stop execution; any other runtime error does.

Between a step's translation and the simulator stand what only the grounded instance decides: a walk is skipped
when the agent is already there (a FIND while it sits or lies), an unplugged appliance is plugged in before
it is switched on, and a closed container is opened before something inside it is grabbed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from graphthink.envs.virtualhome.env import StepResult, VirtualHomeEnv
from graphthink.envs.virtualhome.goals import Goal
from graphthink.envs.virtualhome.grounding import Grounder, GroundingError, Line, Obj, expand
from graphthink.plan import Step
from gtdomain.ir import Domain

ERROR_CATEGORIES = ("parsing", "hallucination", "argument_count", "wrong_order", "missing_step", "affordance",
                    "additional_step")


@dataclass(frozen=True)
class PlanRun:
    """What happened when a plan was executed. `error` is "" or one of ERROR_CATEGORIES (or "other")."""

    success: bool
    executable: bool
    error: str = ""
    message: str = ""
    failed_step: int | None = None
    script: tuple[str, ...] = ()
    unmet: tuple[str, ...] = ()
    additional_steps: int = 0
    results: tuple[StepResult, ...] = field(default=(), repr=False)
    class_success: bool = False  # the goal holds for some same-class instances (Goal.unmet by_class)
    final_graph: Mapping | None = field(default=None, repr=False, compare=False)  # the scene after the run


def _held(env: VirtualHomeEnv) -> frozenset[int]:
    return frozenset(e["to_id"] for e in env.graph()["edges"]
                     if e["from_id"] == env.char_id and e["relation_type"] in ("HOLDS_RH", "HOLDS_LH"))


def _near(graph: Mapping, char_id: int, target: int, relations: tuple[str, ...] = ("CLOSE",)) -> bool:
    """Whether the agent has one of `relations` to `target` (CLOSE: within reach; INSIDE: in that room)."""
    return any(e["from_id"] == char_id and e["to_id"] == target and e["relation_type"] in relations
               for e in graph["edges"])


def _navigate(env: VirtualHomeEnv, line: Line) -> Line | None:
    """How to carry out a WALK of a translation: skipped when the agent is already close to the target (or in
    that room); a FIND (reach for it) while the agent sits or lies, as VirtualHome's programs do."""
    if line.action not in ("WALK", "RUN") or len(line.objects) != 1:
        return line
    target = line.objects[0].id
    g = env.graph()
    if _near(g, env.char_id, target, ("CLOSE", "INSIDE")):
        return None
    char = next(n for n in g["nodes"] if n["id"] == env.char_id)
    if {"SITTING", "LYING"} & set(char["states"]):
        return Line("FIND", line.objects, line.step)
    return line


def _prerequisites(env: VirtualHomeEnv, line: Line) -> tuple[Line, ...]:
    """The lines a step's instance needs before `line`, known only once it is grounded (the plan's class-level
    scene says `plugged(television)` when any television is, and `inside(glass, cupboard)` for some glass):
    a [PLUGIN] before switching on an unplugged appliance; before a [GRAB] of something in a closed container,
    a walk to the container if the agent is not close to it, an [OPEN], and a walk back to the object."""
    if len(line.objects) != 1 or line.action not in ("SWITCHON", "GRAB"):
        return ()
    target = line.objects[0]
    g = env.graph()
    nodes = {n["id"]: n for n in g["nodes"]}
    node = nodes.get(target.id)
    if node is None:
        return ()
    if line.action == "SWITCHON":
        unplugged = "PLUGGED_OUT" in node["states"] and "HAS_PLUG" in node.get("properties", ())
        return (Line("PLUGIN", line.objects, line.step),) if unplugged else ()
    closed = [nodes[e["to_id"]] for e in g["edges"]
              if e["from_id"] == target.id and e["relation_type"] == "INSIDE" and e["to_id"] in nodes
              and "CLOSED" in nodes[e["to_id"]]["states"] and nodes[e["to_id"]]["category"] != "Rooms"]
    out: list[Line] = []
    for c in closed:
        box = (Obj(c["class_name"], c["id"]),)
        if not _near(g, env.char_id, c["id"]):
            out.append(Line("WALK", box, line.step))
        out.append(Line("OPEN", box, line.step))
    if any(x.action == "WALK" for x in out):
        out.append(Line("WALK", line.objects, line.step))
    return tuple(out)


def run_plan(domain: Domain, steps: Sequence[Step], graph: Mapping, goal: Goal) -> PlanRun:
    """Ground each step in the current state (from the scene and the plan alone), execute its lines, and check
    `goal` on the final graph."""
    env = VirtualHomeEnv(dict(graph))
    grounder = Grounder(graph, env.char_id, steps)
    if not steps:
        return PlanRun(False, False, "parsing", "the plan has no steps")
    additional = 0
    failure: tuple[str, str, int] | None = None
    for i, step in enumerate(steps):
        grounder.moved(env.graph())
        try:
            lines = expand(domain, step, i, grounder, _held(env))
        except GroundingError as err:
            failure = (err.category, str(err), i)
            break
        for line in lines:
            todo = _navigate(env, line)
            if todo is None:
                continue
            for part in (*_prerequisites(env, todo), todo):
                res = env.step(part.text())
                if res.ok:
                    continue
                if res.category == "additional_step":
                    additional += 1
                    continue
                failure = (res.category, res.message, i)
                break
            if failure is not None:
                break
        if failure is not None:
            break
    unmet = tuple(goal.unmet(env.graph(), env.executed()))
    script = env.executed()
    if failure is not None:
        return PlanRun(False, False, failure[0], failure[1], failure[2], script, unmet, additional, tuple(env.history),
                       final_graph=env.graph())
    by_class = not unmet or not goal.unmet(env.graph(), script, by_class=True)
    return PlanRun(not unmet, True, "", "", None, script, unmet, additional, tuple(env.history), by_class,
                   env.graph())
