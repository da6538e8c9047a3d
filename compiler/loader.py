"""Read a root .gt file with everything it extends or imports, and its member data files."""

from __future__ import annotations

import gc
import json
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from compiler import ast
from compiler.diagnostics import Diagnostic
from compiler.syntax import _COMMENT_OR_STRING, parse_text


@dataclass
class Unit:
    """One parsed file and how it was reached (`root`, `extends` or `import`)."""

    source: ast.SourceFile
    role: str


@dataclass
class Program:
    """The root file and all files it reaches, in dependency order (bases first)."""

    root: str
    units: list[Unit] = field(default_factory=list)
    texts: dict[str, str] = field(default_factory=dict)
    data_members: dict[tuple[str, str, str], tuple[str, ...]] = field(default_factory=dict)
    data_texts: dict[str, str] = field(default_factory=dict)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    unusable: bool = False


MAX_SOURCE_BYTES = 64 * 2**20  # a .gt file, comments included (docs/language.md, "Limits")
MAX_CODE_BYTES = 4 * 2**20  # its text outside comments
MAX_DATA_BYTES = 16 * 2**20  # a member data file


def _mb(n: int) -> str:
    return f"{n / 2**20:.1f} MB"


def read_limited(path: Path, limit: int, what: str) -> tuple[bytes | None, str]:
    """The bytes of a regular file of at most `limit` bytes, or None and the reason it cannot be used.
    Never blocks on a FIFO or device and never reads more than limit + 1 bytes."""
    try:
        info = path.stat()
    except FileNotFoundError:
        return None, "file not found"
    except OSError as err:
        return None, f"cannot be read ({err.strerror})"
    if stat.S_ISDIR(info.st_mode):
        return None, f"is a directory, not a {what}"
    if not stat.S_ISREG(info.st_mode):
        return None, f"is not a regular file (a FIFO, socket or device), not a {what}"
    if info.st_size > limit:
        return None, f"is {_mb(info.st_size)}; a {what} may be at most {_mb(limit)} (docs/language.md, Limits)"
    try:
        with path.open("rb") as fh:
            raw = fh.read(limit + 1)
    except OSError as err:
        return None, f"cannot be read ({err.strerror})"
    if len(raw) > limit:
        return None, f"grew past {_mb(limit)} while being read; a {what} may be at most {_mb(limit)}"
    return raw, ""


def read_source(path: Path) -> tuple[str | None, str]:
    """Text of a source file, or None and the reason it cannot be used."""
    raw, why = read_limited(path, MAX_SOURCE_BYTES, ".gt file")
    if raw is None:
        return None, why
    if b"\x00" in raw:
        return None, "is a binary file, not .gt text"
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        line = raw.count(b"\n", 0, err.start) + 1
        column = err.start - (raw.rfind(b"\n", 0, err.start) + 1) + 1
        return None, f"is not UTF-8 text (invalid byte 0x{raw[err.start]:02x} at line {line}, column {column})"
    code = len(_COMMENT_OR_STRING.sub(lambda m: m.group() if m.group().startswith('"') else "", text))
    if code > MAX_CODE_BYTES:
        return None, (f"holds {_mb(code)} of declarations outside comments; the limit is {_mb(MAX_CODE_BYTES)} "
                      "(docs/language.md, Limits): split it with 'import', or list large meta-classes in a "
                      "member data file")
    return text.removeprefix("\ufeff"), ""


@contextmanager
def _gc_paused() -> Iterator[None]:
    """Pause the cycle collector while parsing: the parser allocates many short-lived acyclic objects and
    repeated collections make large files (thousands of subtasks) parse superlinearly."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def display_path(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def load_program(root: Path | str) -> Program:
    root_path = Path(root)
    program = Program(root=display_path(root_path))
    text, why = read_source(root_path)
    if text is None:
        program.unusable = True
        program.diagnostics.append(Diagnostic("E801", why, ast.Span(program.root, 0, 0)))
        return program
    _load(root_path, text, "root", program, stack=[])
    return program


def _load(path: Path, text: str, role: str, program: Program, stack: list[Path]) -> None:
    shown = display_path(path)
    program.texts[shown] = text
    with _gc_paused():
        source, diags = parse_text(text, shown)
    program.diagnostics += diags
    if source is None:
        return
    stack = [*stack, path.resolve()]
    for decl in source.declarations:
        if isinstance(decl, ast.IncludeDecl):
            _include(path, decl, program, stack)
        elif isinstance(decl, ast.MetaclassDecl) and decl.mode == "data":
            _data_members(path, decl, program)
    program.units.append(Unit(source, role))


def _include(path: Path, decl: ast.IncludeDecl, program: Program, stack: list[Path]) -> None:
    target = (path.parent / decl.path).resolve()
    if target in stack:
        chain = " -> ".join(display_path(p) for p in [*stack[stack.index(target):], target])
        program.diagnostics.append(Diagnostic(
            "E502", f"'{decl.kind}' cycle: {chain}", decl.span,
            expected="an acyclic chain of extends/import", found=chain,
            suggestion="remove one of the includes in the cycle"))
        return
    if any(u.source.path == display_path(target) for u in program.units):
        return  # already loaded through another include
    text, why = read_source(target)
    if text is None:
        siblings = sorted(p.name for p in path.parent.glob("*.gt"))
        from compiler.diagnostics import did_you_mean
        program.diagnostics.append(Diagnostic(
            "E501", f"cannot {decl.kind} \"{decl.path}\": {why}", decl.span,
            expected="a readable UTF-8 .gt file, relative to this file", found=str(target),
            suggestion=did_you_mean(Path(decl.path).name, siblings)))
        return
    _load(target, text, decl.kind, program, stack)


def _data_members(path: Path, decl: ast.MetaclassDecl, program: Program) -> None:
    file = (path.parent / decl.data_file).resolve()
    key = (display_path(path), decl.name, decl.data_file)
    data_bytes, why = read_limited(file, MAX_DATA_BYTES, "member data file")
    try:
        raw = data_bytes.decode("utf-8") if data_bytes is not None else None
    except UnicodeDecodeError as err:
        raw, why = None, f"is not UTF-8 text (invalid byte at offset {err.start})"
    if raw is None:
        program.diagnostics.append(Diagnostic(
            "E503", f"member data file \"{decl.data_file}\" cannot be read", decl.span,
            expected="a JSON or text file relative to this .gt file", found=f"{display_path(file)}: {why}"))
        return
    program.data_texts[display_path(file)] = raw
    if file.suffix == ".json":
        try:
            data = json.loads(raw)
        except json.JSONDecodeError as err:
            program.diagnostics.append(Diagnostic(
                "E504", f"\"{decl.data_file}\" is not valid JSON: {err.msg} at line {err.lineno}", decl.span))
            return
        if decl.data_key:
            if not isinstance(data, dict) or decl.data_key not in data:
                keys = sorted(data) if isinstance(data, dict) else []
                from compiler.diagnostics import did_you_mean
                program.diagnostics.append(Diagnostic(
                    "E503", f"key \"{decl.data_key}\" not found in \"{decl.data_file}\"", decl.span,
                    expected="one of: " + ", ".join(keys[:12]), found=decl.data_key,
                    suggestion=did_you_mean(decl.data_key, keys)))
                return
            data = data[decl.data_key]
        if not isinstance(data, list) or not all(isinstance(x, str) and x.isidentifier() for x in data):
            bad = next((x for x in data if not (isinstance(x, str) and x.isidentifier())), None) \
                if isinstance(data, list) else None
            program.diagnostics.append(Diagnostic(
                "E504", f"members in \"{decl.data_file}\" must be a JSON list of names", decl.span,
                expected="a list of identifiers", found=repr(bad) if isinstance(data, list) else type(data).__name__))
            return
        members = tuple(data)
    else:
        members = tuple(line.strip() for line in raw.splitlines() if line.strip() and not line.startswith("#"))
    program.data_members[key] = members
