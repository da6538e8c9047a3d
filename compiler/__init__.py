"""gtc: the GraphThink domain compiler (.gt -> task graph, prompts, rewards, grammar, translations)."""

from __future__ import annotations

from pathlib import Path

from compiler.diagnostics import CompileError, Diagnostic
from compiler.version import COMPILER_VERSION
from gtdomain.ir import Domain


def check_file(path: str | Path) -> tuple[Domain | None, list[Diagnostic], dict[str, str]]:
    """Compile `path`; return the domain (None on errors), every diagnostic and the source texts."""
    from compiler.loader import load_program  # the parser (lark) loads here, so the IR imports alone
    from compiler.semantic import analyze

    program = load_program(path)
    domain, diags = analyze(program)
    return domain, diags, program.texts


def compile_file(path: str | Path) -> Domain:
    """Compile a .gt file (with what it extends or imports) into the domain IR, or raise CompileError."""
    domain, diags, texts = check_file(path)
    if domain is None:
        raise CompileError(diags, texts)
    return domain


__all__ = ["COMPILER_VERSION", "CompileError", "Diagnostic", "Domain", "check_file", "compile_file"]
