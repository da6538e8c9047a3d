"""The domain IR: what the compiler emits and the runtime reads (pydantic, JSON, versioned)."""

from __future__ import annotations

from functools import cached_property

from pydantic import BaseModel, ConfigDict, Field, model_validator

IR_SCHEMA_VERSION = "1.1"  # 1.1: the start set is stored (`start_subtasks`), references checked on load


class Model(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class Term(Model):
    """A parameter (`kind="param"`), a constant (`kind="const"`) or the wildcard `_` (`kind="any"`).
    `suffix` names a derived object: `o + "Sliced"` is the slice of whatever `o` is bound to."""

    kind: str
    value: str
    suffix: str = ""

    def ground(self, binding: dict[str, str]) -> str:
        base = binding.get(self.value, self.value) if self.kind == "param" else self.value
        return base + self.suffix

    def text(self) -> str:
        return f'{self.value} + "{self.suffix}"' if self.suffix else self.value


class Literal(Model):
    predicate: str
    args: tuple[Term, ...] = ()
    positive: bool = True
    count: int = 1

    def ground(self, binding: dict[str, str]) -> tuple[str, ...]:
        return (self.predicate, *(a.ground(binding) for a in self.args))

    def text(self) -> str:
        inner = f"({', '.join(a.text() for a in self.args)})" if self.args else ""
        return ("" if self.positive else "not ") + self.predicate + inner


class MetaClass(Model):
    name: str
    description: str = ""
    members: tuple[str, ...]


class Predicate(Model):
    name: str
    params: tuple[str, ...] = ()
    gloss: str = ""


class ExclusiveGroup(Model):
    """At most one ground atom over these predicates holds at a time."""

    predicates: tuple[str, ...]
    description: str = ""


class Param(Model):
    name: str
    classes: tuple[str, ...]
    default: str | None = None


class Subtask(Model):
    name: str
    label: str
    params: tuple[Param, ...]
    template: str = ""
    pre: tuple[Literal, ...] = ()
    post: tuple[Literal, ...] = ()

    def signature(self) -> str:
        """`PickupObject(obj|mov)`: the node as the prompt shows it."""
        return f"{self.name}({', '.join('|'.join(p.classes) for p in self.params)})"


class Edge(Model):
    source: str
    target: str
    origin: str  # "compatibility" | "allow"
    binding: dict[str, str] = Field(default_factory=dict)
    established: tuple[str, ...] = ()


class EdgeOverride(Model):
    kind: str
    source: str
    target: str
    reason: str = ""


class TargetAction(Model):
    name: str
    params: tuple[str, ...] = ()
    description: str = ""


class Target(Model):
    name: str
    description: str = ""
    actions: tuple[TargetAction, ...] = ()


class Step(Model):
    action: str
    args: tuple[Term, ...] = ()


class Translation(Model):
    subtask: str
    params: tuple[str, ...]
    steps: tuple[Step, ...]


class CriticalStep(Model):
    subtask: str
    args: tuple[Term, ...]


class TaskType(Model):
    name: str
    description: str = ""
    params: tuple[Param, ...]
    templates: tuple[str, ...]
    goal: tuple[Literal, ...]
    critical: tuple[CriticalStep, ...] = ()


class SourceRef(Model):
    path: str
    sha256: str


class Domain(Model):
    """A compiled domain. `edges` is the task graph; `translations[target][subtask]` the expansions."""

    schema_version: str = IR_SCHEMA_VERSION
    compiler_version: str
    name: str
    description: str = ""
    sources: tuple[SourceRef, ...] = ()
    metaclasses: tuple[MetaClass, ...]
    predicates: tuple[Predicate, ...]
    init: tuple[Literal, ...] = ()
    exclusive: tuple[ExclusiveGroup, ...] = ()
    subtasks: tuple[Subtask, ...]
    edges: tuple[Edge, ...]
    overrides: tuple[EdgeOverride, ...] = ()
    targets: tuple[Target, ...] = ()
    translations: dict[str, dict[str, Translation]] = Field(default_factory=dict)
    tasks: tuple[TaskType, ...] = ()
    start_subtasks: tuple[str, ...]  # subtasks whose preconditions the initial state allows (computed by gtc)

    @model_validator(mode="after")
    def _references(self) -> Domain:
        """Every subtask, meta-class and predicate a part of the IR names is declared in it."""
        subs, classes = {s.name for s in self.subtasks}, {m.name for m in self.metaclasses}
        preds = {p.name for p in self.predicates}
        named = {"subtask": [*self.start_subtasks, *(x for e in self.edges for x in (e.source, e.target)),
                             *(t for table in self.translations.values() for t in table),
                             *(c.subtask for t in self.tasks for c in t.critical)],
                 "meta-class": [c for s in (*self.subtasks, *self.tasks) for p in s.params for c in p.classes],
                 "predicate": [lit.predicate for lit in (*self.init, *(x for s in self.subtasks for x in s.pre),
                                                         *(x for s in self.subtasks for x in s.post),
                                                         *(x for t in self.tasks for x in t.goal))]}
        for kind, known in (("subtask", subs), ("meta-class", classes), ("predicate", preds)):
            bad = sorted(set(named[kind]) - known)
            if bad:
                raise ValueError(f"the IR names undeclared {kind}(s): {', '.join(bad)}")
        return self

    @cached_property
    def subtask_by_name(self) -> dict[str, Subtask]:
        return {s.name: s for s in self.subtasks}

    @cached_property
    def metaclass_by_name(self) -> dict[str, MetaClass]:
        return {m.name: m for m in self.metaclasses}

    @cached_property
    def task_by_name(self) -> dict[str, TaskType]:
        return {t.name: t for t in self.tasks}

    @cached_property
    def edge_set(self) -> frozenset[tuple[str, str]]:
        return frozenset((e.source, e.target) for e in self.edges)

    @cached_property
    def successors(self) -> dict[str, tuple[str, ...]]:
        out: dict[str, list[str]] = {s.name: [] for s in self.subtasks}
        for e in self.edges:
            out[e.source].append(e.target)
        return {k: tuple(v) for k, v in out.items()}

    @cached_property
    def derived_suffixes(self) -> tuple[str, ...]:
        """Suffixes of derived objects (`o + "Sliced"`) used anywhere in the domain."""
        lits = [lit for s in self.subtasks for lit in (*s.pre, *s.post)] + [lit for t in self.tasks for lit in t.goal]
        return tuple(sorted({a.suffix for lit in lits for a in lit.args if a.suffix}))

    def member_classes(self, member: str) -> tuple[str, ...]:
        return tuple(m.name for m in self.metaclasses if member in m.members)

    def to_json(self) -> str:
        return self.model_dump_json(indent=2)

    @classmethod
    def from_json(cls, text: str) -> Domain:
        return cls.model_validate_json(text)
