"""`gtc compile`: write every artifact of a domain into a build directory, atomically.

The directory is assembled in a sibling temp dir and renamed into place only when complete, so a failed
or interrupted build never leaves a partial directory. A build whose manifest records the same source
hashes and compiler version is up to date and is not redone (use force=True to rebuild).
"""

from __future__ import annotations

import hashlib
import json
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from compiler.export import write_graph_files, write_translation_files
from compiler.ir import IR_SCHEMA_VERSION, Domain
from compiler.version import COMPILER_VERSION

Writer = Callable[[Domain, Path], list[str]]


@dataclass(frozen=True)
class BuildResult:
    output: Path
    rebuilt: bool
    files: list[str]


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _writers() -> list[Writer]:
    from compiler.backends.decoding import write_decoding_files
    from compiler.backends.prompt import write_prompt_files
    from compiler.backends.rewards import write_reward_files

    return [write_ir_files, write_graph_files, write_prompt_files, write_reward_files,
            write_decoding_files, write_translation_files]


def write_ir_files(domain: Domain, out: Path) -> list[str]:
    (out / "domain.json").write_text(domain.to_json(), encoding="utf-8")
    schema = Domain.model_json_schema()
    schema["$id"] = f"graphthink-domain-ir-{IR_SCHEMA_VERSION}"
    (out / "domain.schema.json").write_text(json.dumps(schema, indent=1), encoding="utf-8")
    return ["domain.json", "domain.schema.json"]


def sources_unchanged(manifest_path: Path) -> bool:
    """True when the manifest's compiler and IR schema versions and every recorded source hash still match."""
    try:
        manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
        if (manifest.get("compiler_version"), manifest.get("ir_schema_version")) != (COMPILER_VERSION,
                                                                                     IR_SCHEMA_VERSION):
            return False
        return all(Path(s["path"]).is_file() and _sha(Path(s["path"])) == s["sha256"] for s in manifest["sources"])
    except (OSError, ValueError, KeyError, TypeError):
        return False


def is_up_to_date(output: Path, root: str | None = None) -> bool:
    """Is `output` a complete build of `root` (any root if None) from unchanged sources?"""
    manifest_path = Path(output) / "manifest.json"
    if root is not None:
        from compiler.loader import display_path

        try:
            if json.loads(manifest_path.read_text(encoding="utf-8")).get("root") != display_path(Path(root)):
                return False
        except (OSError, ValueError, AttributeError):
            return False
    return sources_unchanged(manifest_path)


def build(domain: Domain, output: Path, force: bool = False) -> BuildResult:
    output = Path(output)
    if not force and output.is_dir() and is_up_to_date(output):
        manifest = json.loads((output / "manifest.json").read_text(encoding="utf-8"))
        return BuildResult(output, False, sorted(manifest["files"]))
    output.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{output.name}.tmp-", dir=output.parent))
    try:
        files: list[str] = []
        for writer in _writers():
            files += writer(domain, staging)
        manifest = {
            "domain": domain.name,
            "root": domain.sources[0].path if domain.sources else "",
            "compiler_version": COMPILER_VERSION,
            "ir_schema_version": IR_SCHEMA_VERSION,
            "sources": [{"path": s.path, "sha256": s.sha256} for s in domain.sources],
            "files": {name: _sha(staging / name) for name in sorted(files)},
            "counts": {"subtasks": len(domain.subtasks), "edges": len(domain.edges), "tasks": len(domain.tasks)},
        }
        (staging / "manifest.json").write_text(json.dumps(manifest, indent=1), encoding="utf-8")
        _swap_into_place(staging, output)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return BuildResult(output, True, sorted([*files, "manifest.json"]))


def _swap_into_place(staging: Path, output: Path) -> None:
    if output.exists() and not output.is_dir():
        raise NotADirectoryError(f"{output} exists and is not a directory")
    old = None
    if output.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{output.name}.old-", dir=output.parent))
        old.rmdir()
        output.rename(old)
    staging.rename(output)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
