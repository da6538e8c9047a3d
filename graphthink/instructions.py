"""Which task does a free instruction ask for, and does a plan reach its goal?

`match_task` reads an instruction against the domain's task templates (`say "Put a hot {o} in {the r}."`): a
template whose placeholders match the words of scene objects of the right meta-class gives the task type and
its arguments, so a plan for "Put a hot potato on the dining table" can be checked against the goal
`hot(Potato), in(Potato, DiningTable)` instead of only against the task graph. `goal_check` runs the plan in
the type-level plan simulator (graphthink.simulate) from the scene's initial state and lists the goal literals
that do not hold at the end.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

from graphthink.datasets.text import article, plural, words
from graphthink.plan import Step
from graphthink.simulate import simulate, task_goal
from gtdomain.ir import Domain, TaskType

MAX_INSTRUCTION_CHARS = 2000  # longer instructions are refused (docs/planner.md, Limits)
_PLACEHOLDER = re.compile(r"\{(?:(a|an|the) )?(\w+)\}(s?)")


@dataclass(frozen=True)
class TaskMatch:
    task: str
    args: Mapping[str, str]
    template: str

    def goal_text(self, domain: Domain) -> list[str]:
        task = domain.task_by_name[self.task]
        return [_ground_text(lit, self.args) for lit in task.goal]


def _ground_text(lit, values: Mapping[str, str]) -> str:
    atom = lit.ground(dict(values))
    core = f"{atom[0]}({', '.join(atom[1:])})" if len(atom) > 1 else atom[0]
    return ("" if lit.positive else "not ") + core + (f" * {lit.count}" if lit.count > 1 else "")


_PLACE_WORDS = re.compile(r"\b(in|on|into|onto|inside|to|at)\b")  # "put it on/in/into the X" say the same


def _norm(text: str) -> str:
    text = re.sub(r"\s+", " ", re.sub(r"[^\w\s]", " ", text.lower())).strip()
    return _PLACE_WORDS.sub("in", text)


def _forms(name: str) -> dict[str, str]:
    """Every way a template can render object type `name`, normalised -> name."""
    phrase = words(name)
    out = {}
    for p in (phrase, plural(phrase)):
        for form in (p, article(p), f"the {p}"):
            out[_norm(form)] = name
    return out


@lru_cache(maxsize=64)
def _template_regex(template: str) -> tuple[re.Pattern, tuple[str, ...]]:
    parts, names, pos = [], [], 0
    for m in _PLACEHOLDER.finditer(template):
        parts.append(re.escape(_norm(template[pos:m.start()])))
        parts.append(r"\s*(.+?)\s*")
        names.append(m.group(2))
        pos = m.end()
    parts.append(re.escape(_norm(template[pos:])))
    body = "".join(parts)
    body = re.sub(r"(\\ )+", r"\\s*", body)
    return re.compile(rf"^\s*{body}\s*$"), tuple(names)


def match_task(domain: Domain, instruction: str, env_objects: Mapping[str, Iterable[str]]) -> TaskMatch | None:
    """The first task template the instruction fits, with arguments among the scene's objects; else None."""
    text = _norm(instruction)
    scene = {c: list(v) for c, v in env_objects.items()}
    for task in domain.tasks:
        forms = {p.name: _param_forms(domain, task, p.name, scene) for p in task.params}
        for template in task.templates:
            regex, names = _template_regex(template)
            m = regex.match(text)
            if m is None:
                continue
            args: dict[str, str] = {}
            for name, value in zip(names, m.groups(), strict=True):
                got = forms.get(name, {}).get(_norm(value))
                if got is None or args.get(name, got) != got:
                    break
                args[name] = got
            else:
                for p in task.params:
                    if p.name not in args and p.default:
                        args[p.name] = p.default
                if all(p.name in args for p in task.params):
                    return TaskMatch(task.name, args, template)
    return None


def _param_forms(domain: Domain, task: TaskType, name: str, scene: Mapping[str, list[str]]) -> dict[str, str]:
    param = next(p for p in task.params if p.name == name)
    out: dict[str, str] = {}
    for cls in param.classes:
        for member in scene.get(cls, ()):
            out.update(_forms(member))
    return out


def goal_check(domain: Domain, match: TaskMatch, env_objects: Mapping[str, Iterable[str]],
               steps: Sequence[Step]) -> list[str]:
    """Goal literals of `match` that do not hold after running `steps` (ill-formed steps are skipped: the
    graph check reports them); empty when the plan reaches the goal."""
    goal = task_goal(domain, match.task, dict(match.args))
    trace = simulate(domain, {c: list(v) for c, v in env_objects.items()}, list(steps), goal)
    return [g.text() for g in trace.goal.unmet] if trace.goal is not None else []


GOAL_REACHED, GOAL_NOT_REACHED, GOAL_NOT_CHECKED = "reached", "not_reached", "not_checked"


@dataclass(frozen=True)
class PlanChecks:
    """What was checked about a plan, each under its own name (never one "valid" for all of it).

    graph: non-empty, every step a subtask with the right arguments, every transition a task-graph edge;
    objects: every argument is an object of the step's meta-class in the scene; state: every precondition
    holds when its step runs (type-level semantics); goal: the matched task's goal holds at the end
    (`not_checked` when the instruction matches no task template)."""

    graph: bool
    objects: bool
    state: bool
    goal: str
    task: TaskMatch | None
    goal_unmet: tuple[str, ...]

    @property
    def passed(self) -> bool:
        """Every check that could be made passed (a goal that could not be checked is not a failure)."""
        return self.graph and self.objects and self.state and self.goal != GOAL_NOT_REACHED

    def to_json(self, domain: Domain) -> dict:
        task = None if self.task is None else {"type": self.task.task, "args": dict(self.task.args),
                                               "goal": self.task.goal_text(domain)}
        return {"checks": {"graph": self.graph, "objects": self.objects, "state": self.state, "goal": self.goal},
                "task": task, "goal_unmet": list(self.goal_unmet)}


def check_plan(domain: Domain, instruction: str, env_objects: Mapping[str, Iterable[str]],
               steps: Sequence[Step]) -> PlanChecks:
    from graphthink.planner.verify import Level, verify_steps

    env = {c: list(v) for c, v in env_objects.items()}
    v = verify_steps(domain, list(steps), env)
    results = v.trace.steps if v.trace is not None else ()  # the simulate() trace the verifier read
    graph = bool(steps) and v.ok(Level.PARSE, Level.EDGE) and all(r.bound.ok for r in results)
    objects = all(not r.absent for r in results)  # arguments not scene objects of their meta-classes
    match = match_task(domain, instruction, env)
    unmet: list[str] = []
    goal = GOAL_NOT_CHECKED
    if match is not None:
        unmet = goal_check(domain, match, env, steps)
        goal = GOAL_NOT_REACHED if unmet or not steps else GOAL_REACHED
    return PlanChecks(graph, objects, v.ok(Level.STATE) and bool(steps), goal, match, tuple(unmet))
