"""`gtc compile`: write every artifact of a domain into a build directory, atomically.

The directory is assembled in a sibling temp dir and renamed into place only when complete, so a failed
or interrupted build never leaves a partial directory (compiler.atomic). An existing output directory is
replaced only when it is a build made by gtc (its manifest lists every file in it); anything else is refused.
A build whose manifest records the same source hashes, compiler version and output file hashes is up to
date and is not redone (use force=True to rebuild).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from compiler.atomic import publish_dir
from compiler.export import write_graph_files, write_translation_files
from compiler.version import COMPILER_VERSION
from gtdomain.ir import IR_SCHEMA_VERSION, Domain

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


def _manifest(output: Path) -> dict | None:
    try:
        manifest = json.loads((output / "manifest.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return manifest if isinstance(manifest, dict) and isinstance(manifest.get("files"), dict) else None


def is_gtc_build(output: Path) -> bool:
    """A directory gtc made: a manifest, and no file in it that the manifest does not list."""
    manifest = _manifest(Path(output))
    if manifest is None:
        return False
    listed = {*manifest["files"], "manifest.json"}
    present = {p.relative_to(output).as_posix() for p in Path(output).rglob("*") if not p.is_dir()}
    return present <= listed


def sources_unchanged(output: Path) -> bool:
    """True when the compiler and IR schema versions, every recorded source hash and every output file hash
    still match."""
    manifest = _manifest(Path(output))
    try:
        if manifest is None or (manifest.get("compiler_version"), manifest.get("ir_schema_version")) != (
                COMPILER_VERSION, IR_SCHEMA_VERSION):
            return False
        sources_ok = all(Path(s["path"]).is_file() and _sha(Path(s["path"])) == s["sha256"]
                         for s in manifest["sources"])
        return sources_ok and all((Path(output) / name).is_file() and _sha(Path(output) / name) == sha
                                  for name, sha in manifest["files"].items())
    except (OSError, ValueError, KeyError, TypeError):
        return False


def is_up_to_date(output: Path, root: str | None = None) -> bool:
    """Is `output` a complete, unmodified build of `root` (any root if None) from unchanged sources?"""
    manifest = _manifest(Path(output))
    if manifest is None:
        return False
    if root is not None:
        from compiler.loader import display_path

        if manifest.get("root") != display_path(Path(root)):
            return False
    return sources_unchanged(Path(output))


def build(domain: Domain, output: Path, force: bool = False) -> BuildResult:
    output = Path(output)
    if not force and output.is_dir() and is_up_to_date(output):
        return BuildResult(output, False, sorted([*_manifest(output)["files"], "manifest.json"]))

    def fill(staging: Path) -> list[str]:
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
        return files

    files = publish_dir(output, fill, is_gtc_build, what="a gtc build")
    return BuildResult(output, True, sorted([*files, "manifest.json"]))
