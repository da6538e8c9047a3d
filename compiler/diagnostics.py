"""Diagnostics: collected (never first-error-only), rendered as `file:line:col: error[CODE]: message`."""

from __future__ import annotations

import difflib
import json
from collections.abc import Iterable
from dataclasses import asdict, dataclass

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


@dataclass(frozen=True)
class Diagnostic:
    code: str
    message: str
    span: Span
    severity: str = "error"
    expected: str = ""
    found: str = ""
    suggestion: str = ""

    @property
    def is_error(self) -> bool:
        return self.severity == "error"

    def location(self) -> str:
        if self.span.line <= 0:
            return self.span.file
        return f"{self.span.file}:{self.span.line}:{self.span.column}"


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
    head = f"{diag.location()}: {diag.severity}[{diag.code}]: {diag.message}"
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
    return "\n".join(lines)


def render_json(diags: list[Diagnostic]) -> str:
    rows = []
    for d in diags:
        row = asdict(d)
        row["file"], row["line"], row["column"] = d.span.file, d.span.line, d.span.column
        del row["span"]
        rows.append(row)
    return json.dumps(rows, indent=2, ensure_ascii=False)


class CompileError(Exception):
    """Raised by the Python API when a domain has errors; carries every diagnostic."""

    def __init__(self, diagnostics: list[Diagnostic], sources: dict[str, str] | None = None):
        self.diagnostics = diagnostics
        self.sources = sources or {}
        errors = [d for d in diagnostics if d.is_error]
        first = render_text(errors[0], self.sources) if errors else "compilation failed"
        super().__init__(f"{len(errors)} error(s); first:\n{first}")
