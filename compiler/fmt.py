"""`gtc fmt`: canonical layout of .gt files from their syntax tree, keeping every comment.

The formatter re-emits every token of the parse tree in order (strings verbatim), so the formatted
file has the same syntax tree and compiles to the same IR; only whitespace and line breaks change.
Layout: one declaration per line, block bodies indented by two spaces, `pre`/`post` aligned, blank
lines kept (collapsed to one) and forced around blocks, lists wrapped at 120 columns after `,` `;` or before `|`.
Comments: a full-line comment stays in front of the line it preceded; a same-line comment stays at the
end of its line (when one item holds several comments, they all move in front of it, in source order).
"""

from __future__ import annotations

import bisect
import itertools
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedInput

from compiler.atomic import write_file
from compiler.diagnostics import render_text
from compiler.loader import display_path, read_source
from compiler.syntax import _COMMENT_OR_STRING, LineIndex, grammar_text, parse_text

WIDTH = 120
INDENT = "  "
BLOCKS = {"subtask_decl", "target_decl", "translate_decl", "task_decl"}
ANCHORS = {"=", "+=", "=>", "pre", "post", "init", "say", "goal", "critical", "exclusive"}
SEPARATORS = {",", ";", "|"}
NO_SPACE_BEFORE = {",", ")", ";", ":", "("}


class FormatError(Exception):
    """The text does not parse; carries the rendered diagnostics."""


@lru_cache(maxsize=1)
def _parser() -> Lark:
    return Lark(grammar_text(), parser="lalr", propagate_positions=True,
                maybe_placeholders=True, keep_all_tokens=True)


def _tokens(node: Tree | Token | None) -> Iterator[Token]:
    if node is None:
        return
    if isinstance(node, Token):
        yield node
        return
    for child in node.children:
        yield from _tokens(child)


@dataclass
class _Unit:
    """One output line group: its tokens, indentation depth and where it came from."""

    tokens: list[Token]
    depth: int
    closes_block: bool = False
    opens_block: bool = False

    @property
    def start(self) -> tuple[int, int]:
        return self.tokens[0].line, self.tokens[0].column

    @property
    def end_line(self) -> int:
        last = self.tokens[-1]
        return last.end_line or last.line


@dataclass(frozen=True)
class _Comment:
    text: str
    line: int
    column: int
    full_line: bool


def _units(tree: Tree) -> list[_Unit]:
    units: list[_Unit] = []
    for item in tree.children:
        toks = list(_tokens(item))
        if item.data not in BLOCKS:
            units.append(_Unit(toks, 0))
            continue
        brace = next(i for i, c in enumerate(item.children) if isinstance(c, Token) and c.type == "LBRACE")
        header = [t for c in item.children[:brace + 1] for t in _tokens(c)]
        units.append(_Unit(header, 0, opens_block=True))
        for child in item.children[brace + 1:-1]:
            units.append(_Unit(list(_tokens(child)), 1))
        units.append(_Unit([item.children[-1]], 0, closes_block=True))
    return units


def _comments(text: str) -> list[_Comment]:
    lines = text.split("\n")
    index = LineIndex.of(text)
    out = []
    for m in _COMMENT_OR_STRING.finditer(text):
        if m.group().startswith('"'):
            continue
        line, column = index.position(m.start())
        full = not lines[line - 1][:column - 1].strip()
        out.append(_Comment(m.group().rstrip(), line, column, full))
    return out


def _join(tokens: Sequence[Token]) -> str:
    out: list[str] = []
    prev = ""
    for i, tok in enumerate(tokens):
        value = str(tok)
        if i and value not in NO_SPACE_BEFORE and prev != "(":
            out.append("  " if prev == "pre" and i == 1 else " ")
        out.append(value)
        prev = value
    return "".join(out)


def _layout(unit: _Unit) -> list[str]:
    """The unit's code lines: flat if it fits, else its top-level list wrapped greedily."""
    indent = INDENT * unit.depth
    flat = indent + _join(unit.tokens)
    if len(flat) <= WIDTH:
        return [flat]
    depth, cuts, anchor = 0, [], None
    for i, tok in enumerate(unit.tokens):
        value = str(tok)
        if value == "(":
            depth += 1
        elif value == ")":
            depth -= 1
        elif depth == 0 and value in SEPARATORS:
            cuts.append(i if value == "|" else i + 1)  # `|` starts the continuation line
        elif depth == 0 and value in ANCHORS and not cuts:
            anchor = i + 1
    if not cuts or anchor is None:
        return [flat]
    pieces, start = [], 0
    for cut in [anchor, *cuts, len(unit.tokens)]:
        if cut > start:
            pieces.append(unit.tokens[start:cut])
        start = cut
    head = indent + _join(pieces[0])
    align = len(head) + 1 if len(head) + 1 <= 60 else len(indent) + 4
    lines = [head + " " + _join(pieces[1])]
    for piece in pieces[2:]:
        text = _join(piece)
        if len(lines[-1]) + 1 + len(text) <= WIDTH:
            lines[-1] += " " + text
        else:
            lines.append(" " * align + text)
    return lines


def format_text(text: str, path: str = "<text>") -> str:
    """The canonical form of `text`; raises FormatError with rendered diagnostics if it does not parse."""
    _, diags = parse_text(text, path)
    syntax = [d for d in diags if d.code in ("E001", "E002", "E003")]
    if syntax:
        raise FormatError("\n".join(render_text(d, {path: text}) for d in syntax))
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as err:  # parse_text accepted it, so this cannot happen; keep the promise anyway
        raise FormatError(f"{path}:{err.line}:{err.column}: error[E001]: cannot parse") from None
    units = _units(tree)
    leading: dict[int, list[_Comment]] = {i: [] for i in range(len(units) + 1)}
    trailing: dict[int, list[_Comment]] = {i: [] for i in range(len(units))}
    starts, ends = [u.start for u in units], [u.end_line for u in units]
    for c in _comments(text):
        if c.full_line:  # in front of the first item that ends on or after its line
            leading[bisect.bisect_left(ends, c.line)].append(c)
        else:  # after the code before it on its line
            trailing[bisect.bisect_left(starts, (c.line, c.column)) - 1].append(c)
    blank_before = list(itertools.accumulate((not line.strip() for line in text.split("\n")), initial=0))

    out: list[str] = []
    last_line = 0  # last source line of the previously emitted element
    after_block = False  # the previous top-level element closed a block
    opened = False  # the previous element opened a block (no blank line directly after '{')

    def emit(lines: list[str], first: int, last: int, forced: bool, allowed: bool = True) -> None:
        nonlocal last_line, opened
        blank = first > last_line + 1 and blank_before[first - 1] > blank_before[last_line]
        if out and allowed and not opened and (forced or blank):
            out.append("")
        out.extend(lines)
        last_line, opened = last, False

    for i in range(len(units) + 1):
        unit = units[i] if i < len(units) else None
        top = unit is None or (unit.depth == 0 and not unit.closes_block)
        group_forced = top and (after_block or (unit is not None and unit.opens_block))
        indent = INDENT * (1 if unit is not None and (unit.depth or unit.closes_block) else 0)
        before, trail = leading[i], trailing.get(i, [])
        inside = [c for c in before if unit is not None and c.line > unit.start[0]]
        if trail and (inside or len(trail) > 1):  # several comments within one item: all in front, in order
            before = sorted(before + trail, key=lambda c: (c.line, c.column))
            trail = []
        for j, c in enumerate(before):
            emit([indent + c.text], c.line, c.line, forced=group_forced and j == 0)
        if unit is None:
            break
        lines = _layout(unit)
        if trail:
            lines[-1] += "  " + trail[0].text
        last = max([unit.end_line] + [c.line for c in trail])
        emit(lines, unit.start[0], last, forced=group_forced and not before, allowed=not unit.closes_block)
        after_block, opened = unit.closes_block, unit.opens_block
    return "\n".join(out) + "\n" if out else ""


def _expand(paths: Sequence[str]) -> list[Path]:
    out: list[Path] = []
    for p in map(Path, paths):
        out += sorted(p.rglob("*.gt")) if p.is_dir() else [p]
    return out


def format_paths(files: Sequence[str], check: bool = False) -> int:
    """Format files (directories: every .gt below) in place, or with `check` only report; -> exit code."""
    code = 0
    for path in _expand(files):
        shown = display_path(path)
        text, why = read_source(path)
        if text is None:
            print(f"{shown}: error[E801]: {why}", file=sys.stderr)
            code = max(code, 2)
            continue
        try:
            new = format_text(text, shown)
        except FormatError as err:
            print(err, file=sys.stderr)
            code = max(code, 1)
            continue
        if new == text:
            continue
        if check:
            print(f"would reformat {shown}", file=sys.stderr)
            code = max(code, 1)
        else:
            write_file(path, new)
            print(f"formatted {shown}", file=sys.stderr)
    return code
