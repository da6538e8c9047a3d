"""Diagnostics: collected (never first-error-only), rendered as `file:line:col: error[CODE]: message`."""

from __future__ import annotations

import difflib
import json
from collections.abc import Iterable
from dataclasses import dataclass
from enum import Enum

from compiler.ast import Span

CODES: dict[str, str] = {
    "E001": "syntax error: unexpected token",
    "E002": "syntax error: unexpected character",
    "E003": "invalid string escape",
    "E004": "missing or repeated domain declaration",
    "E101": "undefined meta-class",
    "E102": "undefined predicate",
    "E103": "undefined subtask",
    "E104": "undefined name in a literal or step",
    "E105": "duplicate declaration",
    "E106": "duplicate parameter",
    "E201": "predicate arity mismatch",
    "E202": "subtask arity mismatch",
    "E203": "default binding is not a member of the parameter's meta-class",
    "E204": "meta-class mismatch",
    "E205": "empty meta-class",
    "E301": "unknown translation target",
    "E302": "unknown target action",
    "E303": "target action arity mismatch",
    "E304": "translation parameters differ from the subtask's",
    "E401": "task goal that no subtask achieves",
    "E402": "critical subtask not in the domain",
    "E403": "template placeholder names no parameter",
    "E404": "task without instruction templates or goals",
    "E405": "no subtask can start from the initial state",
    "E501": "included file not found or unreadable",
    "E502": "cycle in extends/import",
    "E503": "member data file or key not found",
    "E504": "member data file is not valid",
    "E601": "contradictory preconditions",
    "E602": "contradictory effects",
    "E801": "unusable input",
    "W701": "subtask unreachable from any start",
    "W702": "subtask cannot lead to completion",
    "W703": "subtask without a translation for a declared target",
    "W704": "domain without 'init': start nodes are every subtask whose preconditions need nothing",
}


class Severity(str, Enum):
    ERROR = "error"
    WARNING = "warning"


# Bound to the code table: E codes are errors, W codes warnings; a diagnostic takes its code's severity.
SEVERITY: dict[str, Severity] = {c: Severity.WARNING if c.startswith("W") else Severity.ERROR for c in CODES}


@dataclass(frozen=True)
class Related:
    """Another place a diagnostic points at (`first declared here`)."""

    message: str
    span: Span


@dataclass(frozen=True)
class Diagnostic:
    code: str
    message: str
    span: Span
    expected: str = ""
    found: str = ""
    suggestion: str = ""
    related: tuple[Related, ...] = ()

    def __post_init__(self) -> None:
        if self.code not in SEVERITY:
            raise ValueError(f"unknown diagnostic code {self.code!r}")

    @property
    def severity(self) -> Severity:
        return SEVERITY[self.code]

    @property
    def is_error(self) -> bool:
        return self.severity is Severity.ERROR

    def fails(self, level: Severity) -> bool:
        """Whether this diagnostic stops compilation at error level `level` (WARNING: warnings stop it too)."""
        return self.is_error or level is Severity.WARNING

    def location(self) -> str:
        return _location(self.span)


def _location(span: Span) -> str:
    return span.file if span.line <= 0 else f"{span.file}:{span.line}:{span.column}"


def did_you_mean(name: str, candidates: Iterable[str]) -> str:
    """`did you mean 'X'?` for the closest candidate, or an empty string."""
    pool = sorted(set(candidates))
    close = difflib.get_close_matches(name, pool, n=1, cutoff=0.6)
    if not close:
        lowered = {c.lower(): c for c in pool}
        if name.lower() in lowered:
            close = [lowered[name.lower()]]
    return f"did you mean '{close[0]}'?" if close else ""


def render_text(diag: Diagnostic, sources: dict[str, str]) -> str:
    """Human-readable form with the source line and a caret under the span."""
    head = f"{diag.location()}: {diag.severity.value}[{diag.code}]: {diag.message}"
    lines = [head]
    text = sources.get(diag.span.file)
    if text is not None and diag.span.line >= 1:
        src_lines = text.split("\n")  # lines as the parser counts them (only \n ends one)
        if diag.span.line <= len(src_lines):
            src = src_lines[diag.span.line - 1].rstrip("\r").replace("\t", " ")
            width = 1
            if diag.span.end_line == diag.span.line and diag.span.end_column > diag.span.column:
                width = diag.span.end_column - diag.span.column
            gutter = f"{diag.span.line:>5} | "
            lines.append(gutter + src)
            lines.append(" " * (len(gutter) - 2) + "| " + " " * (diag.span.column - 1) + "^" * width)
    if diag.expected:
        lines.append(f"  expected: {diag.expected}")
    if diag.found:
        lines.append(f"  found:    {diag.found}")
    if diag.suggestion:
        lines.append(f"  help:     {diag.suggestion}")
    lines += [f"  note:     {_location(r.span)}: {r.message}" for r in diag.related]
    return "\n".join(lines)


def render_json(diags: list[Diagnostic]) -> str:
    rows = [{"code": d.code, "message": d.message, "severity": d.severity.value, "expected": d.expected,
             "found": d.found, "suggestion": d.suggestion, "file": d.span.file, "line": d.span.line,
             "column": d.span.column,
             "related": [{"message": r.message, "file": r.span.file, "line": r.span.line, "column": r.span.column}
                         for r in d.related]}
            for d in diags]
    return json.dumps(rows, indent=2, ensure_ascii=False)


class CompileError(Exception):
    """Raised by the Python API when a domain has diagnostics at its error level; carries every diagnostic."""

    def __init__(self, diagnostics: list[Diagnostic], sources: dict[str, str] | None = None,
                 level: Severity = Severity.ERROR):
        self.diagnostics = diagnostics
        self.sources = sources or {}
        failing = [d for d in diagnostics if d.fails(level)]
        first = render_text(failing[0], self.sources) if failing else "compilation failed"
        kind = "error(s)" if level is Severity.ERROR else "error(s) or warning(s)"
        super().__init__(f"{len(failing)} {kind}; first:\n{first}")


class CompileWarning(UserWarning):
    """A compiled domain's warning (gtc's W codes), issued by the Python API below its error level."""
