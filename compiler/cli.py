"""`gtc`: check, compile, draw, explain and format .gt domains. Never prints a Python traceback."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from compiler import check_file
from compiler.atomic import OutputError
from compiler.diagnostics import Diagnostic, Severity, render_json, render_text

EXIT_OK, EXIT_DIAGNOSTICS, EXIT_UNUSABLE, EXIT_INTERNAL = 0, 1, 2, 3


def _report(diags: list[Diagnostic], texts: dict[str, str], fmt: str) -> None:
    stream = sys.stderr
    if fmt == "json":
        print(render_json(diags), file=sys.stdout)
        return
    for d in diags:
        print(render_text(d, texts), file=stream)
    errors = sum(d.is_error for d in diags)
    warnings = len(diags) - errors
    if diags:
        print(f"{errors} error(s), {warnings} warning(s)", file=stream)


def _exit_code(diags: list[Diagnostic], level: Severity = Severity.ERROR) -> int:
    if any(d.code == "E801" for d in diags):
        return EXIT_UNUSABLE
    return EXIT_DIAGNOSTICS if any(d.fails(level) for d in diags) else EXIT_OK


def _level(args: argparse.Namespace) -> Severity:
    return Severity.WARNING if args.werror else Severity.ERROR


def cmd_check(args: argparse.Namespace) -> int:
    all_diags: list[Diagnostic] = []
    texts: dict[str, str] = {}
    for path in args.files:
        _, diags, file_texts = check_file(path)
        texts.update(file_texts)
        all_diags += [d for d in diags if d not in all_diags]
    _report(all_diags, texts, args.format)
    code = _exit_code(all_diags, _level(args))
    if args.format == "text" and code == EXIT_OK:
        print(f"ok: {', '.join(args.files)}", file=sys.stderr)
    return code


def _compile_or_report(path: str, fmt: str = "text"):
    domain, diags, texts = check_file(path)
    if domain is None:
        _report(diags, texts, fmt)
        return None, _exit_code(diags)
    warnings = [d for d in diags if not d.is_error]
    if warnings and fmt == "text":
        _report(warnings, texts, fmt)
    return domain, EXIT_OK


def cmd_compile(args: argparse.Namespace) -> int:
    from compiler.atomic import check_replaceable
    from compiler.build import build, is_gtc_build, is_up_to_date

    if not args.force and is_up_to_date(Path(args.output), args.file):
        if args.format == "json":
            print(json.dumps({"output": str(args.output), "rebuilt": False}))
        else:
            print(f"up to date: {args.file} -> {args.output}/ (sources unchanged; --force rebuilds)")
        return EXIT_OK
    check_replaceable(Path(args.output), is_gtc_build, "a gtc build")  # refuse before doing any work
    domain, code = _compile_or_report(args.file, args.format)
    if domain is None:
        return code
    result = build(domain, Path(args.output), force=args.force)
    if args.format == "json":
        print(json.dumps({"output": str(args.output), "rebuilt": result.rebuilt, "files": result.files}))
    else:
        state = "compiled" if result.rebuilt else "up to date"
        print(f"{state}: {args.file} -> {args.output}/ ({len(domain.subtasks)} subtasks, "
              f"{len(domain.edges)} edges, {len(result.files)} files)")
    return EXIT_OK


def cmd_graph(args: argparse.Namespace) -> int:
    from compiler.draw import draw_png

    domain, code = _compile_or_report(args.file)
    if domain is None:
        return code
    draw_png(domain, Path(args.png))
    print(f"wrote {args.png} ({len(domain.subtasks)} nodes, {len(domain.edges)} edges)")
    return EXIT_OK


def cmd_explain(args: argparse.Namespace) -> int:
    from compiler.diagnostics import did_you_mean
    from compiler.explain import render_explanation
    from compiler.taskgraph import explain

    domain, code = _compile_or_report(args.file)
    if domain is None:
        return code
    for name in (args.source, args.target):
        if name not in domain.subtask_by_name:
            hint = did_you_mean(name, domain.subtask_by_name)
            print(f"gtc explain: error: no subtask '{name}' in domain '{domain.name}'"
                  + (f"; {hint}" if hint else f" (subtasks: {', '.join(domain.subtask_by_name)})"), file=sys.stderr)
            return EXIT_DIAGNOSTICS
    transition = explain(domain, args.source, args.target)
    print(render_explanation(domain, args.source, args.target, transition))
    return EXIT_OK


def cmd_fmt(args: argparse.Namespace) -> int:
    from compiler.fmt import format_paths

    return format_paths(args.files, check=args.check)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gtc", description="The GraphThink domain compiler.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("check", help="report every diagnostic of one or more .gt files")
    p.add_argument("files", nargs="+")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("--Werror", dest="werror", action="store_true", help="treat warnings as errors (exit 1)")
    p.set_defaults(run=cmd_check)
    p = sub.add_parser("compile", help="compile a domain into a build directory")
    p.add_argument("file")
    p.add_argument("-o", "--output", required=True, help="output directory (written atomically)")
    p.add_argument("--force", action="store_true", help="rebuild even if the sources are unchanged")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.set_defaults(run=cmd_compile)
    p = sub.add_parser("graph", help="draw the task graph as a PNG")
    p.add_argument("file")
    p.add_argument("--png", required=True)
    p.set_defaults(run=cmd_graph)
    p = sub.add_parser("explain", help="why is SOURCE -> TARGET (not) an edge?")
    p.add_argument("file")
    p.add_argument("source")
    p.add_argument("target")
    p.set_defaults(run=cmd_explain)
    p = sub.add_parser("fmt", help="format .gt files canonically (in place)")
    p.add_argument("files", nargs="+")
    p.add_argument("--check", action="store_true", help="only report files that would change")
    p.set_defaults(run=cmd_fmt)
    p = sub.add_parser("suggest", help="ask the LLM for a new skill's precondition/effect interface")
    p.add_argument("file")
    p.add_argument("name")
    p.add_argument("steps", help='low-level steps, e.g. "WALK(o); GRAB(o); PUTIN(o, WashingMachine)"')
    p.add_argument("--model", default=None, help="model directory for the runtime's transformers backend "
                   "(default: the bundled SmolLM2-135M-Instruct)")
    p.set_defaults(run=cmd_suggest)
    return parser


def cmd_suggest(args: argparse.Namespace) -> int:
    from compiler.suggest import suggest

    return suggest(args)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except KeyboardInterrupt:
        print("gtc: interrupted", file=sys.stderr)
        return 130
    except OutputError as err:
        print(f"gtc {args.command}: error: {err}", file=sys.stderr)
        return EXIT_UNUSABLE
    except MemoryError:
        print(f"gtc {args.command}: error: out of memory (see the size limits in docs/language.md)", file=sys.stderr)
        return EXIT_UNUSABLE
    except OSError as err:
        print(f"gtc {args.command}: error: {err.strerror or err}: {err.filename or ''}".rstrip(": "), file=sys.stderr)
        return EXIT_UNUSABLE
    except Exception as err:
        if os.environ.get("GTC_DEBUG"):
            raise
        print(f"gtc {args.command}: internal error: {type(err).__name__}: {err} "
              "(rerun with GTC_DEBUG=1 for a traceback, and please report it)", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
