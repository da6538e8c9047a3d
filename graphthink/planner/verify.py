"""Plan verification (paper 3.1.4) plus state-level checks, with feedback that says what would fix each error.

Levels: parsing (the output contract), node (known subtask, argument count, objects in O_env of the parameter's
meta-classes), edge (first step a start subtask, every transition an edge of the task graph) and state
(preconditions hold when the step runs, effects progressed with graphthink.semantics). Error kinds follow the
Embodied Agent Interface: parsing, hallucination, arg_count, transition, precondition, empty.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

from compiler.ir import Domain, Literal
from graphthink.plan import ParsedCompletion, Step
from graphthink.semantics import Binding, State, apply, bind, class_members, initial_state, unmet

MAX_LISTED = 15


@dataclass(frozen=True)
class PlanError:
    kind: str  # parsing | hallucination | arg_count | transition | precondition | empty
    step: int  # 1-based step number, 0 for the whole output
    message: str
    fix: str = ""

    def feedback(self) -> str:
        where = f"Step {self.step}: " if self.step else ""
        return f"{where}{self.message}" + (f" Fix: {self.fix}" if self.fix else "")

    def to_dict(self) -> dict:
        return {"kind": self.kind, "step": self.step, "message": self.message, "fix": self.fix}


@dataclass(frozen=True)
class Verification:
    steps: tuple[Step, ...]
    errors: tuple[PlanError, ...] = field(default=())
    parse_ok: bool = True
    node_ok: bool = True
    edge_ok: bool = True
    state_ok: bool = True

    @property
    def graph_ok(self) -> bool:
        """The paper's graph verification: V_node * V_edge on a parsed, non-empty plan."""
        return self.parse_ok and self.node_ok and self.edge_ok and bool(self.steps)

    @property
    def valid(self) -> bool:
        return self.graph_ok and self.state_ok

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


def _check_node(domain: Domain, i: int, step: Step, binding: Binding,
                env_objects: Mapping[str, Iterable[str]]) -> list[PlanError]:
    errs = []
    for prm in binding.subtask.params:
        value = binding.values[prm.name]
        allowed = env_members(domain, env_objects, prm.classes)
        if value not in allowed:
            cls = "|".join(prm.classes)
            msg = f"{step.text()}: '{value}' is not an object of class {cls} in this scene."
            errs.append(PlanError("hallucination", i, msg,
                                  f"use one of the {cls} objects: {_listing(allowed) or '(none)'}."))
    return errs


def verify_steps(domain: Domain, steps: Sequence[Step], env_objects: Mapping[str, Iterable[str]],
                 extra_state: Iterable[tuple[str, ...]] = ()) -> Verification:
    """Node-, edge- and state-level verification of a parsed plan."""
    if not steps:
        return Verification((), (PlanError("empty", 0, "The plan has no steps.",
                                           "list the subtasks that complete the instruction."),),
                            node_ok=False)
    errors: list[PlanError] = []
    node_ok = edge_ok = state_ok = True
    state: State = initial_state(domain, env_objects, extra_state)
    prev: str | None = None
    label = {s.name: s.label for s in domain.subtasks}
    for i, step in enumerate(steps, 1):
        b = bind(domain, step)
        if isinstance(b, str):
            node_ok = False
            if step.action not in domain.subtask_by_name:
                errors.append(PlanError("hallucination", i, f"'{step.action}' is not a subtask.",
                                        f"use one of: {', '.join(s.name for s in domain.subtasks)}."))
                prev = None
            else:
                sub = domain.subtask_by_name[step.action]
                errors.append(PlanError("arg_count", i, f"{step.text()}: {b}.", f"write it as {sub.signature()}."))
                prev = step.action
            continue
        node_errs = _check_node(domain, i, step, b, env_objects)
        node_ok = node_ok and not node_errs
        errors += node_errs
        succ = domain.start_subtasks if i == 1 else domain.successors.get(prev, ()) if prev else None
        if succ is not None and step.action not in succ:
            edge_ok = False
            what = "The plan cannot start with" if i == 1 else f"{step.action} cannot follow {prev}:"
            where = "start with" if i == 1 else f"after {prev} use"
            errors.append(PlanError("transition", i, f"{what} {step.text()} (no such edge in the task graph).",
                                    f"{where} one of: {', '.join(f'{n} [{label[n]}]' for n in succ)}."))
        missing = [] if node_errs else unmet(state, b.subtask.pre, b.values)
        if missing:
            state_ok = False
            lit = missing[0]
            fixes = _establishers(domain, lit, b.values)
            fix = f"first add a step such as {' or '.join(fixes)}." if fixes else "reorder the steps."
            errors.append(PlanError("precondition", i, f"{step.text()} needs '{_gloss(domain, lit, b.values)}', "
                                    "which does not hold at this point.", fix))
        state = apply(state, b)
        prev = step.action
    return Verification(tuple(steps), tuple(errors), True, node_ok, edge_ok, state_ok)


def verify_completion(domain: Domain, parsed: ParsedCompletion, env_objects: Mapping[str, Iterable[str]],
                      extra_state: Iterable[tuple[str, ...]] = ()) -> Verification:
    """Verify a parsed model output: format errors first, then the plan's steps."""
    if not parsed.ok:
        fix = 'answer exactly <think>...</think><answer>{"high_level": ["Action(Arg, ...)", ...]}</answer>.'
        detail = parsed.detail.rstrip(".") + "."
        err = PlanError("parsing", 0, f"Output format error ({parsed.error or 'step'}): {detail}", fix)
        if parsed.steps:
            inner = verify_steps(domain, parsed.steps, env_objects, extra_state)
            return Verification(inner.steps, (err, *inner.errors), False, inner.node_ok, inner.edge_ok,
                                inner.state_ok)
        return Verification((), (err,), False, False, False, False)
    return verify_steps(domain, parsed.steps, env_objects, extra_state)
