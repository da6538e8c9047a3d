"""Load a compiled domain: from a .gt file (compiled on the fly), a build directory, or an IR JSON file."""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from compiler import Severity, compile_file
from gtdomain.ir import Domain

REPO_ROOT = Path(__file__).resolve().parent.parent


def resource(relpath: str | Path) -> Path:
    """A shipped file named by its path in the repository (`domains/alfred.gt`, `domains/data/...`): the
    installed package's copy (the wheel ships domains/ as graphthink/domains) or, in a checkout, the
    repository's."""
    shipped = resources.files("graphthink").joinpath(str(relpath))
    return Path(str(shipped)) if shipped.is_file() else REPO_ROOT / relpath


DEFAULT_DOMAIN = resource("domains/alfred.gt")


def row_domain(row: Mapping[str, Any]) -> str:
    """The domain a dataset row was written for: its `domain` field (a repository path such as
    `domains/virtualhome.gt`), domains/alfred.gt where absent."""
    return row.get("domain") or "domains/alfred.gt"


@lru_cache(maxsize=16)
def _load(path: str, mtime: float, level: Severity) -> Domain:
    p = Path(path)
    if p.is_dir():
        return Domain.from_json((p / "domain.json").read_text(encoding="utf-8"))
    if p.suffix == ".json":
        return Domain.from_json(p.read_text(encoding="utf-8"))
    return compile_file(p, level)


def load_domain(path: str | Path | None = None, level: Severity = Severity.ERROR) -> Domain:
    """The domain IR for `path` (default: domains/alfred.gt). A .gt file is compiled at error level `level`
    (compiler.compile_file: CompileError on errors, on warnings too with Severity.WARNING, else each warning
    issued once as a CompileWarning); a build dir or IR JSON was checked when gtc wrote it."""
    p = Path(path) if path is not None else DEFAULT_DOMAIN
    if not p.exists():
        raise FileNotFoundError(f"domain not found: {p}")
    stamp = max((f.stat().st_mtime for f in ([p] if p.is_file() else p.iterdir())), default=0.0)
    return _load(str(p.resolve()), stamp, level)
