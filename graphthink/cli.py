"""`graphthink` command line: each subcommand lives in graphthink/commands/<name>.py with `register()`."""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
import warnings

import graphthink.commands as commands


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="graphthink", description=__doc__.split(":")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"graphthink.commands.{info.name}")
        module.register(sub)
    return parser


def _show_compile_warnings() -> None:
    """A domain's compile warnings are printed as gtc prints them (their text, without Python's source line)."""
    from compiler import CompileWarning

    default = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        if issubclass(category, CompileWarning):
            print(message, file=sys.stderr)
        else:
            default(message, category, filename, lineno, file, line)

    warnings.showwarning = show


def main(argv: list[str] | None = None) -> int:
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
    args = build_parser().parse_args(argv)
    _show_compile_warnings()
    try:
        return int(args.run(args) or 0)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except MemoryError:
        print(f"graphthink {args.command}: error: out of memory (see the size limits in the docs)", file=sys.stderr)
        return 1
    except Exception as err:
        from compiler.atomic import OutputRefused
        from compiler.diagnostics import CompileError

        if isinstance(err, OutputRefused):
            print(f"graphthink {args.command}: error: {err}", file=sys.stderr)
            return 2
        if isinstance(err, OSError) and err.strerror and err.filename:
            print(f"graphthink {args.command}: error: {err.filename}: {err.strerror}", file=sys.stderr)
            return 1

        if isinstance(err, CompileError):
            print(str(err), file=sys.stderr)
            return 1
        if os.environ.get("GRAPHTHINK_DEBUG"):
            raise
        print(f"graphthink {args.command}: error: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
