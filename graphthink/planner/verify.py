"""Plan verification (paper 3.1.4) plus state-level checks, with feedback that says what would fix each error.

Levels: parsing (the output contract), node (known subtask, argument count, objects in O_env of the parameter's
meta-classes), edge (first step a start subtask, every transition an edge of the task graph) and state
(preconditions hold when the step runs): each a reading of the graphthink.simulate trace. Error kinds follow the
Embodied Agent Interface: parsing, hallucination, arg_count, transition, precondition, empty, and affordance (one
object in two arguments of a step, `PutObject(Bowl, Bowl)`: a state-level error, as state-aware decoding refuses
it, while the task graph and its grammar admit it).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum

from graphthink.plan import ParsedCompletion, Step
from graphthink.semantics import class_members
from graphthink.simulate import StepResult, StepStatus, Trace, simulate
from gtdomain.ir import Domain, Literal

MAX_LISTED = 15


class ErrorKind(str, Enum):
    """Error kinds of the Embodied Agent Interface, each at one verification level."""

    PARSING = "parsing"
    EMPTY = "empty"
    HALLUCINATION = "hallucination"
    ARG_COUNT = "arg_count"
    TRANSITION = "transition"
    PRECONDITION = "precondition"
    AFFORDANCE = "affordance"

    def __str__(self) -> str:
        return self.value


class Level(str, Enum):
    PARSE = "parse"
    NODE = "node"
    EDGE = "edge"
    STATE = "state"


LEVEL = {ErrorKind.PARSING: Level.PARSE, ErrorKind.EMPTY: Level.NODE, ErrorKind.HALLUCINATION: Level.NODE,
         ErrorKind.ARG_COUNT: Level.NODE, ErrorKind.TRANSITION: Level.EDGE, ErrorKind.PRECONDITION: Level.STATE,
         ErrorKind.AFFORDANCE: Level.STATE}


@dataclass(frozen=True)
class PlanError:
    kind: ErrorKind
    step: int  # 1-based step number, 0 for the whole output
    message: str
    fix: str = ""

    def feedback(self) -> str:
        where = f"Step {self.step}: " if self.step else ""
        return f"{where}{self.message}" + (f" Fix: {self.fix}" if self.fix else "")

    def to_dict(self) -> dict:
        return {"kind": self.kind.value, "step": self.step, "message": self.message, "fix": self.fix}


@dataclass(frozen=True)
class Verification:
    """A verified plan: its steps, the errors found (each at one Level) and the simulator's trace (None when
    the output had no steps to simulate)."""

    steps: tuple[Step, ...]
    errors: tuple[PlanError, ...] = field(default=())
    trace: Trace | None = None

    @property
    def failed(self) -> frozenset[Level]:
        return frozenset(LEVEL[e.kind] for e in self.errors)

    def ok(self, *levels: Level) -> bool:
        """No error at any of `levels`."""
        return self.failed.isdisjoint(levels)

    @property
    def graph_ok(self) -> bool:
        """The paper's graph verification: V_node * V_edge on a parsed, non-empty plan."""
        return self.ok(Level.PARSE, Level.NODE, Level.EDGE) and bool(self.steps)

    @property
    def valid(self) -> bool:
        return self.graph_ok and self.ok(Level.STATE)

    def feedback(self) -> list[str]:
        return [e.feedback() for e in self.errors]


def _listing(names: Iterable[str]) -> str:
    names = list(names)
    more = f", ... ({len(names) - MAX_LISTED} more)" if len(names) > MAX_LISTED else ""
    return ", ".join(names[:MAX_LISTED]) + more


def env_members(domain: Domain, env_objects: Mapping[str, Iterable[str]], classes: Sequence[str]) -> list[str]:
    """The scene's objects of these meta-classes (see semantics.class_members), sorted."""
    return sorted(class_members(domain, env_objects, classes))


def _gloss(domain: Domain, lit: Literal, values: Mapping[str, str]) -> str:
    pred = next((p for p in domain.predicates if p.name == lit.predicate), None)
    ground = lit.ground(dict(values))
    if pred is not None and pred.gloss:
        text = pred.gloss
        for name, value in zip(pred.params, ground[1:], strict=False):
            text = text.replace("{" + name + "}", value)
    else:
        text = f"{lit.predicate}({', '.join(ground[1:])})"
    return text if lit.positive else f"not ({text})"


def _match(post: Literal, atom: tuple[str, ...]) -> dict[str, str] | None:
    """Parameter values under which the effect `post` grounds to `atom` (None if it cannot)."""
    binding: dict[str, str] = {}
    for t, a in zip(post.args, atom[1:], strict=True):
        if t.kind != "param":
            if t.ground({}) != a:
                return None
        elif not a.endswith(t.suffix) or binding.setdefault(t.value, a[: len(a) - len(t.suffix)]) != \
                a[: len(a) - len(t.suffix)]:
            return None
    return binding


def _establishers(domain: Domain, lit: Literal, values: Mapping[str, str]) -> list[str]:
    """Ground steps whose effects make `lit` true (for the feedback's fix)."""
    atom = lit.ground(dict(values))
    out = []
    for sub in domain.subtasks:
        for post in sub.post:
            if post.predicate != lit.predicate or post.positive != lit.positive or len(post.args) != len(lit.args):
                continue
            binding = _match(post, atom)
            if binding is None:
                continue
            members = {p.name: {m for c in p.classes for m in domain.metaclass_by_name[c].members}
                       for p in sub.params}
            if any(v not in members.get(k, {v}) for k, v in binding.items()):
                continue
            args = [binding.get(p.name, p.default or f"<{'|'.join(p.classes)}>") for p in sub.params]
            out.append(f"{sub.name}({', '.join(args)})")
    return out[:3]


def _step_errors(domain: Domain, env_objects: Mapping[str, Iterable[str]], r: StepResult,
                 prev: Step | None) -> list[PlanError]:
    """The errors of one simulated step: node (binding, scene objects), edge, state (first unmet precondition)."""
    i, step = r.index + 1, r.step
    if r.status is StepStatus.UNKNOWN_SUBTASK:
        return [PlanError(ErrorKind.HALLUCINATION, i, f"'{step.action}' is not a subtask.",
                          f"use one of: {', '.join(s.name for s in domain.subtasks)}.")]
    b = r.bound.binding
    if b is None:
        sub = domain.subtask_by_name[step.action]
        return [PlanError(ErrorKind.ARG_COUNT, i, f"{step.text()}: {r.bound.message}.",
                          f"write it as {sub.signature()}.")]
    errors = []
    values = [b.values[p.name] for p in b.subtask.params]
    twice = next((v for v in values if values.count(v) > 1), None)
    if twice is not None:
        errors.append(PlanError(ErrorKind.AFFORDANCE, i, f"{step.text()}: '{twice}' cannot fill two arguments of one "
                                "step.", "give each argument a different object."))
    for prm in b.subtask.params:
        if prm.name in r.absent:
            cls, allowed = "|".join(prm.classes), env_members(domain, env_objects, prm.classes)
            errors.append(PlanError(ErrorKind.HALLUCINATION, i, f"{step.text()}: '{b.values[prm.name]}' is not an "
                                    f"object of class {cls} in this scene.",
                                    f"use one of the {cls} objects: {_listing(allowed) or '(none)'}."))
    if r.edge is False:
        succ = domain.start_subtasks if prev is None else domain.successors.get(prev.action, ())
        what = "The plan cannot start with" if prev is None else f"{step.action} cannot follow {prev.action}:"
        where = "start with" if prev is None else f"after {prev.action} use"
        label = {s.name: s.label for s in domain.subtasks}
        errors.append(PlanError(ErrorKind.TRANSITION, i, f"{what} {step.text()} (no such edge in the task graph).",
                                f"{where} one of: {', '.join(f'{n} [{label[n]}]' for n in succ)}."))
    if r.unmet and not r.absent:
        lit = r.unmet[0]
        fixes = _establishers(domain, lit, b.values)
        fix = f"first add a step such as {' or '.join(fixes)}." if fixes else "reorder the steps."
        errors.append(PlanError(ErrorKind.PRECONDITION, i, f"{step.text()} needs '{_gloss(domain, lit, b.values)}', "
                                "which does not hold at this point.", fix))
    return errors


def verify_steps(domain: Domain, steps: Sequence[Step], env_objects: Mapping[str, Iterable[str]],
                 extra_state: Iterable[tuple[str, ...]] = ()) -> Verification:
    """Node-, edge- and state-level verification of a parsed plan: a reading of its simulate() trace."""
    if not steps:
        return Verification((), (PlanError(ErrorKind.EMPTY, 0, "The plan has no steps.",
                                           "list the subtasks that complete the instruction."),))
    trace = simulate(domain, env_objects, steps, extra=extra_state)
    errors = [e for r in trace.steps
              for e in _step_errors(domain, env_objects, r, steps[r.index - 1] if r.index else None)]
    return Verification(tuple(steps), tuple(errors), trace)


def verify_completion(domain: Domain, parsed: ParsedCompletion, env_objects: Mapping[str, Iterable[str]],
                      extra_state: Iterable[tuple[str, ...]] = ()) -> Verification:
    """Verify a parsed model output: format errors first, then the plan's steps."""
    if not parsed.ok:
        fix = 'answer exactly <think>...</think><answer>{"high_level": ["Action(Arg, ...)", ...]}</answer>.'
        detail = parsed.detail.rstrip(".") + "."
        err = PlanError(ErrorKind.PARSING, 0, f"Output format error ({parsed.error or 'step'}): {detail}", fix)
        if parsed.steps:
            inner = verify_steps(domain, parsed.steps, env_objects, extra_state)
            return Verification(inner.steps, (err, *inner.errors), inner.trace)
        return Verification((), (err,))
    return verify_steps(domain, parsed.steps, env_objects, extra_state)
