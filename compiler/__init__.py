"""gtc: the GraphThink domain compiler (.gt -> task graph, prompts, rewards, grammar, translations)."""

from __future__ import annotations

import warnings
from pathlib import Path

from compiler.diagnostics import CompileError, CompileWarning, Diagnostic, Severity, render_text
from compiler.version import COMPILER_VERSION
from gtdomain.ir import Domain


def check_file(path: str | Path) -> tuple[Domain | None, list[Diagnostic], dict[str, str]]:
    """Compile `path`; return the domain (None on errors), every diagnostic and the source texts."""
    from compiler.loader import load_program  # the parser (lark) loads here, so the IR imports alone
    from compiler.semantic import analyze

    program = load_program(path)
    domain, diags = analyze(program)
    return domain, diags, program.texts


def compile_file(path: str | Path, level: Severity = Severity.ERROR) -> Domain:
    """Compile a .gt file (with what it extends or imports) into the domain IR. Raises CompileError on errors
    and, with `level=Severity.WARNING`, on warnings too (gtc check --Werror); warnings below the level are
    issued as CompileWarning (Python's warnings)."""
    domain, diags, texts = check_file(path)
    if domain is None or any(d.fails(level) for d in diags):
        raise CompileError(diags, texts, level)
    for d in diags:
        warnings.warn(CompileWarning(render_text(d, texts)), stacklevel=2)
    return domain


__all__ = ["COMPILER_VERSION", "CompileError", "CompileWarning", "Diagnostic", "Domain", "Severity", "check_file",
           "compile_file"]
