"""Load a compiled domain: from a .gt file (compiled on the fly), a build directory, or an IR JSON file."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from compiler import compile_file
from gtdomain.ir import Domain

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_DOMAIN = REPO_ROOT / "domains" / "alfred.gt"


@lru_cache(maxsize=16)
def _load(path: str, mtime: float) -> Domain:
    p = Path(path)
    if p.is_dir():
        return Domain.from_json((p / "domain.json").read_text(encoding="utf-8"))
    if p.suffix == ".json":
        return Domain.from_json(p.read_text(encoding="utf-8"))
    return compile_file(p)


def load_domain(path: str | Path | None = None) -> Domain:
    """The domain IR for `path` (default: domains/alfred.gt). Raises compiler.CompileError on bad sources."""
    p = Path(path) if path is not None else DEFAULT_DOMAIN
    if not p.exists():
        raise FileNotFoundError(f"domain not found: {p}")
    stamp = max((f.stat().st_mtime for f in ([p] if p.is_file() else p.iterdir())), default=0.0)
    return _load(str(p.resolve()), stamp)
