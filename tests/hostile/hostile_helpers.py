"""Helpers of the hostile-input suite: run a CLI in-process (or as a real process), and snapshot a directory
so a test can assert that nothing outside the command's own output was created, changed or removed."""

from __future__ import annotations

import hashlib
import os
import stat
import subprocess
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Run:
    code: int
    out: str
    err: str

    @property
    def text(self) -> str:
        return self.out + self.err


def snapshot(root: Path) -> dict[str, tuple]:
    """Every entry under root: kind, mode and (files) content hash."""
    out: dict[str, tuple] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            path = Path(dirpath) / name
            info = path.lstat()
            rel = path.relative_to(root).as_posix()
            if stat.S_ISREG(info.st_mode):
                out[rel] = ("file", stat.S_IMODE(info.st_mode), hashlib.sha256(path.read_bytes()).hexdigest())
            else:
                out[rel] = ("dir" if stat.S_ISDIR(info.st_mode) else "other", stat.S_IMODE(info.st_mode))
    return out


def changed(before: dict, after: dict, allowed: Iterable[str] = ()) -> list[str]:
    """Paths created, changed or removed, except those at or under an `allowed` path."""
    prefixes = tuple(allowed)

    def ok(p: str) -> bool:
        return any(p == a or p.startswith(a.rstrip("/") + "/") for a in prefixes)

    return sorted(p for p in set(before) | set(after) if before.get(p) != after.get(p) and not ok(p))


def call(main: Callable[[list[str]], int], argv: list[str], capsys) -> Run:
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse usage errors
        code = exc.code if isinstance(exc.code, int) else 1
    captured = capsys.readouterr()
    return Run(int(code or 0), captured.out, captured.err)


def spawn(module: str, argv: list[str], cwd: Path, timeout: float = 120) -> Run:
    path = os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env = {**os.environ, "PYTHONPATH": path, "HF_HUB_OFFLINE": "1", "TOKENIZERS_PARALLELISM": "false"}
    proc = subprocess.run([sys.executable, "-m", module, *argv], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=env, stdin=subprocess.DEVNULL)
    return Run(proc.returncode, proc.stdout, proc.stderr)


def assert_clear(run: Run, code: int, fragment: str) -> None:
    """The exit code, the expected words, and no Python traceback."""
    assert run.code == code, (run.code, run.text[-2000:])
    assert fragment in run.text, (fragment, run.text[-2000:])
    assert "Traceback" not in run.text, run.text[-2000:]


