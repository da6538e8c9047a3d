"""Write files and directories atomically, and never delete or overwrite what the tool did not make.

- `write_file(path, data)`: a temp file beside `path`, renamed over it when complete; the new file gets the
  mode a plain `open()` would give (0666 less the umask) or the mode of the file it replaces.
- `publish_dir(output, fill, owned)`: `fill(staging)` writes a complete directory in a sibling temp dir that is
  renamed into place. An existing `output` is replaced only when `owned(output)` says the tool made it (a
  gtc build with its manifest, an eval report); a file, or a directory holding anything else, is refused with
  `OutputRefused`. Temp dirs are named `.NAME.tmp-PID-*` / `.NAME.old-PID-*`: ones left by a killed process
  (PID no longer alive) are removed by the next publish, and a previous output that a kill left set aside
  while its replacement was not yet in place is put back first.

Errors name the user's path, never a temp name (`OutputError`). The runtime uses this module too; it imports
nothing from the runtime.
"""

from __future__ import annotations

import json
import os
import re
import secrets
import shutil
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TypeVar

T = TypeVar("T")


class OutputError(OSError):
    """An output could not be written; the message names the user's path and the reason."""


class OutputRefused(OutputError):
    """The output path holds something the tool did not make, so it is left untouched."""


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def default_mode(directory: bool) -> int:
    return (0o777 if directory else 0o666) & ~_umask()


def _reason(err: OSError) -> str:
    return err.strerror or type(err).__name__


def write_file(path: str | Path, data: str | bytes) -> Path:
    """Write `data` to `path` atomically (temp file + rename); keeps an existing file's mode."""
    return write_chunks(path, [data])


def write_chunks(path: str | Path, chunks: Iterable[str | bytes]) -> Path:
    """Write the chunks to `path` as they come (a generator may still be producing them) through a temp file
    renamed into place at the end; an exception or interrupt removes the temp file. Keeps an existing mode."""
    path = Path(path)
    if path.is_dir():
        raise OutputRefused(f"{path}: is a directory, not a file")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        mode = path.stat().st_mode & 0o7777 if path.is_file() else default_mode(False)
    except OSError as err:
        raise OutputError(f"{path}: cannot write ({_reason(err)})") from err
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}-{secrets.token_hex(4)}")
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "wb") as fh:
            for chunk in chunks:
                fh.write(chunk.encode("utf-8") if isinstance(chunk, str) else chunk)
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except OSError as err:
        tmp.unlink(missing_ok=True)
        raise OutputError(f"{path}: cannot write ({_reason(err)})") from err
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_stale(output: Path, owned: Callable[[Path], bool] | None = None) -> list[Path]:
    """Remove temp dirs of `output` left by dead processes; put back a set-aside previous output (one that
    `owned` recognises, when given) if the kill left no output in its place."""
    pattern = re.compile(rf"^\.{re.escape(output.name)}\.(tmp|old)-(\d+)-[0-9a-f]+$")
    removed = []
    if not output.parent.is_dir():
        return removed
    for entry in sorted(output.parent.iterdir()):
        m = pattern.match(entry.name)
        if m is None or _alive(int(m.group(2))):
            continue
        if m.group(1) == "old" and not output.exists() and entry.is_dir() and (owned is None or owned(entry)):
            entry.rename(output)  # killed between the two renames: the previous output comes back
            continue
        shutil.rmtree(entry, ignore_errors=True) if entry.is_dir() else entry.unlink(missing_ok=True)
        removed.append(entry)
    return removed


def _sibling(output: Path, kind: str) -> Path:
    return output.with_name(f".{output.name}.{kind}-{os.getpid()}-{secrets.token_hex(4)}")


def check_replaceable(output: Path, owned: Callable[[Path], bool], what: str) -> None:
    """Raise OutputRefused unless `output` is absent, an empty directory or one `owned` recognises."""
    if not output.exists() and not output.is_symlink():
        return
    if output.is_symlink() or not output.is_dir():
        raise OutputRefused(f"{output}: exists and is not a directory; refusing to replace it "
                            f"(choose a new path)")
    if any(output.iterdir()) and not owned(output):
        raise OutputRefused(f"{output}: exists and is not {what} (it holds files this tool did not write); "
                            f"refusing to replace it (choose a new or empty directory)")


def check_file_replaceable(path: Path, owned: Callable[[Path], bool], what: str) -> None:
    """Raise OutputRefused unless `path` is absent or a plain file `owned` recognises (one the tool wrote)."""
    if not path.exists() and not path.is_symlink():
        return
    if path.is_symlink() or not path.is_file() or not owned(path):
        raise OutputRefused(f"{path}: exists and is not {what}; refusing to replace it (choose a new path)")


def json_object_with(path: Path, keys: Iterable[str], limit: int = 1 << 30) -> bool:
    """Whether `path` (at most `limit` bytes) holds a JSON object with all of `keys`: a report the tool wrote."""
    try:
        if path.stat().st_size > limit:
            return False
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return False
    return isinstance(data, dict) and all(k in data for k in keys)


def publish_dir(output: str | Path, fill: Callable[[Path], T], owned: Callable[[Path], bool],
                what: str = "a build") -> T:
    """Fill a staging dir with `fill(staging)` and rename it to `output` (see the module docstring)."""
    output = Path(output)
    try:
        output.parent.mkdir(parents=True, exist_ok=True)
        clean_stale(output, owned)
    except OSError as err:
        raise OutputError(f"{output}: cannot write ({_reason(err)})") from err
    check_replaceable(output, owned, what)
    staging = _sibling(output, "tmp")
    try:
        staging.mkdir(mode=0o700)
        result = fill(staging)
        staging.chmod(default_mode(True))
        old = None
        if output.exists():
            old = _sibling(output, "old")
            output.rename(old)
        staging.rename(output)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except OSError as err:
        shutil.rmtree(staging, ignore_errors=True)
        if isinstance(err, OutputError):
            raise
        raise OutputError(f"{output}: cannot write ({_reason(err)})") from err
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return result
