"""Syntax tree of a .gt file: frozen dataclasses, every node carrying its source span."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Span:
    """A 1-based line/column range inside one source file."""

    file: str
    line: int
    column: int
    end_line: int = 0
    end_column: int = 0


@dataclass(frozen=True)
class Term:
    """A literal or step argument: a parameter, a constant, `_`, or `param + "Suffix"`."""

    name: str
    span: Span
    suffix: str = ""

    @property
    def is_wildcard(self) -> bool:
        return self.name == "_"

    def text(self) -> str:
        return f'{self.name} + "{self.suffix}"' if self.suffix else self.name


@dataclass(frozen=True)
class Literal:
    predicate: str
    args: tuple[Term, ...]
    positive: bool
    span: Span
    has_parens: bool = False
    count: int = 1


@dataclass(frozen=True)
class Param:
    name: str
    classes: tuple[str, ...]
    span: Span
    default: str | None = None
    class_spans: tuple[Span, ...] = ()
    default_span: Span | None = None


@dataclass(frozen=True)
class Call:
    """`Name(arg, ...)`: a translation step or a critical subtask."""

    name: str
    args: tuple[Term, ...]
    span: Span


@dataclass(frozen=True)
class DomainDecl:
    name: str
    description: str
    span: Span


@dataclass(frozen=True)
class IncludeDecl:
    """`extends "file.gt"` or `import "file.gt"`."""

    kind: str
    path: str
    span: Span


@dataclass(frozen=True)
class MetaclassDecl:
    name: str
    description: str
    mode: str  # "inline" | "extend" | "data"
    members: tuple[str, ...]
    span: Span
    member_spans: tuple[Span, ...] = ()
    data_file: str = ""
    data_key: str = ""


@dataclass(frozen=True)
class PredicateDecl:
    name: str
    params: tuple[str, ...]
    gloss: str
    span: Span


@dataclass(frozen=True)
class ExclusiveDecl:
    """At most one ground atom of these predicates holds at a time (e.g. one hand)."""

    predicates: tuple[str, ...]
    description: str
    span: Span
    predicate_spans: tuple[Span, ...] = ()


@dataclass(frozen=True)
class InitDecl:
    literals: tuple[Literal, ...]
    span: Span


@dataclass(frozen=True)
class SubtaskDecl:
    name: str
    params: tuple[Param, ...]
    template: str
    pre: tuple[Literal, ...]
    post: tuple[Literal, ...]
    span: Span


@dataclass(frozen=True)
class EdgeRule:
    kind: str  # "allow" | "forbid"
    source: str
    target: str
    reason: str
    span: Span
    source_span: Span | None = None
    target_span: Span | None = None


@dataclass(frozen=True)
class ActionDecl:
    name: str
    params: tuple[str, ...]
    description: str
    span: Span


@dataclass(frozen=True)
class TargetDecl:
    name: str
    description: str
    actions: tuple[ActionDecl, ...]
    span: Span


@dataclass(frozen=True)
class Translation:
    subtask: str
    params: tuple[str, ...]
    steps: tuple[Call, ...]
    span: Span


@dataclass(frozen=True)
class TranslateDecl:
    target: str
    translations: tuple[Translation, ...]
    span: Span


@dataclass(frozen=True)
class TaskDecl:
    name: str
    params: tuple[Param, ...]
    description: str
    say: tuple[str, ...]
    goal: tuple[Literal, ...]
    critical: tuple[Call, ...]
    span: Span
    say_spans: tuple[Span, ...] = ()


Declaration = (
    DomainDecl
    | IncludeDecl
    | MetaclassDecl
    | PredicateDecl
    | InitDecl
    | ExclusiveDecl
    | SubtaskDecl
    | EdgeRule
    | TargetDecl
    | TranslateDecl
    | TaskDecl
)


@dataclass(frozen=True)
class Comment:
    text: str
    line: int
    column: int


@dataclass(frozen=True)
class SourceFile:
    """One parsed file: its declarations in source order and its comments."""

    path: str
    text: str
    declarations: tuple[Declaration, ...]
    comments: tuple[Comment, ...] = field(default=())
