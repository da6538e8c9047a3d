"""Hostile input to every `gtc` command: exit code, one clear message, no traceback, and nothing outside the
command's own output touched (a snapshot of the working directory before and after)."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
from hostile_helpers import REPO, assert_clear, changed, snapshot, spawn

TINY = 'domain tiny "tiny"\npredicate ready\ninit ready\nsubtask Go() "go" {\n  pre ready\n  post not ready\n}\n'


def write(name: str, data: str | bytes) -> Callable[[Path], None]:
    def setup(root: Path) -> None:
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data if isinstance(data, bytes) else data.encode("utf-8"))
    return setup


def fifo(name: str) -> Callable[[Path], None]:
    return lambda root: os.mkfifo(root / name)


def sparse(name: str, size: int) -> Callable[[Path], None]:
    def setup(root: Path) -> None:
        with open(root / name, "wb") as fh:
            fh.truncate(size)
    return setup


def nothing(root: Path) -> None:
    return None


@dataclass(frozen=True)
class Case:
    id: str
    argv: tuple[str, ...]
    code: int
    fragment: str
    setup: Callable[[Path], None] = nothing
    outputs: tuple[str, ...] = ()


def both(*setups: Callable[[Path], None]) -> Callable[[Path], None]:
    def setup(root: Path) -> None:
        for s in setups:
            s(root)
    return setup


CASES = [
    # gtc check: unusable input
    Case("check-missing", ("check", "nope.gt"), 2, "file not found"),
    Case("check-directory", ("check", "domains"), 2, "is a directory"),
    Case("check-binary", ("check", "b.gt"), 2, "binary file", write("b.gt", b"\x7fELF\x00\x01\x02")),
    Case("check-latin1", ("check", "l.gt"), 2, "not UTF-8", write("l.gt", "domain caf\xe9".encode("latin-1"))),
    Case("check-fifo", ("check", "f.gt"), 2, "not a regular file", fifo("f.gt")),
    Case("check-over-64mb", ("check", "big.gt"), 2, "at most 64.0 MB", sparse("big.gt", 65 * 2**20)),
    Case("check-code-over-4mb", ("check", "m.gt"), 2, "outside comments",
         write("m.gt", TINY + "metaclass big = " + ", ".join(f"M{i}" for i in range(700_000)) + "\n")),
    Case("check-json-missing", ("check", "nope.gt", "--format", "json"), 2, '"code": "E801"'),
    # gtc check: diagnostics
    Case("check-empty", ("check", "e.gt"), 1, "E004", write("e.gt", "")),
    Case("check-only-comments", ("check", "c.gt"), 1, "E004", write("c.gt", "// nothing here\n# nor here\n")),
    Case("check-unterminated-string", ("check", "s.gt"), 1, "unterminated string",
         write("s.gt", 'domain x "never closed\n')),
    Case("check-missing-brace", ("check", "b.gt"), 1, "missing '}'", write("b.gt", TINY.rstrip("}\n") + "\n")),
    Case("check-zero-arg-hint", ("check", "z.gt"), 1, "write 'Go()'",
         write("z.gt", TINY.replace("Go()", "Go"))),
    Case("check-keyword-case", ("check", "k.gt"), 1, "keywords are lower case",
         write("k.gt", TINY.replace("predicate ready", "Predicate ready"))),
    Case("check-no-init-warns", ("check", "n.gt"), 0, "W704", write("n.gt", TINY.replace("init ready\n", "")
                                                                      .replace("pre ready", "pre none"))),
    Case("check-bom-ok", ("check", "bom.gt"), 0, "ok: bom.gt", write("bom.gt", "\ufeff" + TINY)),
    Case("check-crlf-ok", ("check", "crlf.gt"), 0, "ok: crlf.gt", write("crlf.gt", TINY.replace("\n", "\r\n"))),
    Case("check-extends-missing", ("check", "x.gt"), 1, "E501", write("x.gt", 'extends "gone.gt"\n' + TINY)),
    Case("check-import-cycle", ("check", "a.gt"), 1, "E502",
         both(write("a.gt", 'import "b.gt"\n' + TINY), write("b.gt", 'import "a.gt"\n'))),
    Case("check-data-missing", ("check", "d.gt"), 1, "E503",
         write("d.gt", TINY + 'metaclass obj from data "none.json"\n')),
    Case("check-data-binary", ("check", "d.gt"), 1, "not UTF-8",
         both(write("d.gt", TINY + 'metaclass obj from data "d.json"\n'), write("d.json", b"\xff\xfe\x00"))),
    Case("check-data-fifo", ("check", "d.gt"), 1, "not a regular file",
         both(write("d.gt", TINY + 'metaclass obj from data "d.txt"\n'), fifo("d.txt"))),
    Case("check-data-too-big", ("check", "d.gt"), 1, "at most 16.0 MB",
         both(write("d.gt", TINY + 'metaclass obj from data "d.txt"\n'), sparse("d.txt", 17 * 2**20))),
    Case("check-data-not-names", ("check", "d.gt"), 1, "E504",
         both(write("d.gt", TINY + 'metaclass obj from data "d.json"\n'), write("d.json", '{"a": 1}'))),
    # gtc check: usage
    Case("check-no-files", ("check",), 2, "the following arguments are required"),
    Case("check-bad-format", ("check", "domains/alfred.gt", "--format", "xml"), 2, "invalid choice"),
    Case("unknown-command", ("frobnicate",), 2, "invalid choice"),
    # gtc compile: outputs
    Case("compile-into-source-dir", ("compile", "domains/alfred.gt", "-o", "domains"), 2, "not a gtc build"),
    Case("compile-into-file", ("compile", "domains/alfred.gt", "-o", "notes.txt"), 2, "is not a directory"),
    Case("compile-into-build-with-user-file", ("compile", "domains/alfred.gt", "-o", "b", "--force"), 2,
         "files this tool did not write", both(write("b/manifest.json", '{"files": {}}'), write("b/mine.txt", "x"))),
    Case("compile-new", ("compile", "domains/alfred.gt", "-o", "build/alfred"), 0, "compiled:", outputs=("build",)),
    Case("compile-into-empty-dir", ("compile", "domains/alfred.gt", "-o", "empty"), 0, "compiled:",
         lambda root: (root / "empty").mkdir(), outputs=("empty",)),
    Case("compile-syntax-error", ("compile", "s.gt", "-o", "out"), 1, "unterminated string",
         write("s.gt", 'domain x "open\n')),
    Case("compile-missing", ("compile", "nope.gt", "-o", "out"), 2, "file not found"),
    Case("compile-no-output-flag", ("compile", "domains/alfred.gt"), 2, "-o/--output"),
    # gtc graph / explain / fmt / suggest
    Case("graph-new", ("graph", "domains/alfred.gt", "--png", "g.png"), 0, "wrote g.png", outputs=("g.png",)),
    Case("graph-onto-directory", ("graph", "domains/alfred.gt", "--png", "domains"), 2, "is a directory"),
    Case("graph-missing", ("graph", "nope.gt", "--png", "g.png"), 2, "file not found"),
    Case("explain-unknown-subtask", ("explain", "domains/alfred.gt", "PickupObjct", "PutObject"), 1,
         "did you mean 'PickupObject'"),
    Case("explain-ok", ("explain", "domains/alfred.gt", "PickupObject", "PutObject"), 0, "PickupObject"),
    Case("fmt-missing", ("fmt", "nope.gt"), 2, "file not found"),
    Case("fmt-binary", ("fmt", "b.gt"), 2, "binary", write("b.gt", b"\x00\x01")),
    Case("fmt-fifo", ("fmt", "f.gt"), 2, "not a regular file", fifo("f.gt")),
    Case("fmt-syntax-error", ("fmt", "s.gt"), 1, "unterminated string", write("s.gt", 'domain x "open\n')),
    Case("fmt-check-reports-only", ("fmt", "--check", "u.gt"), 1, "would reformat u.gt",
         write("u.gt", TINY.replace("init ready", "init    ready"))),
    Case("suggest-missing-domain", ("suggest", "nope.gt", "Fold", "WALK(o)"), 2, "file not found"),
]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_gtc_hostile(case: Case, work: Path, gtc):
    case.setup(work)
    before = snapshot(work)
    run = gtc(*case.argv)
    assert_clear(run, case.code, case.fragment)
    assert changed(before, snapshot(work), case.outputs) == []


def test_compile_output_modes_follow_umask(work: Path, gtc):
    old = os.umask(0o022)
    try:
        assert gtc("compile", "domains/alfred.gt", "-o", "b").code == 0
    finally:
        os.umask(old)
    assert (work / "b").stat().st_mode & 0o777 == 0o755
    for path in (work / "b").rglob("*"):
        assert path.stat().st_mode & 0o777 == (0o755 if path.is_dir() else 0o644), path


def test_compile_twice_is_up_to_date_and_a_deleted_file_rebuilds(work: Path, gtc):
    assert gtc("compile", "domains/alfred.gt", "-o", "b").code == 0
    assert_clear(gtc("compile", "domains/alfred.gt", "-o", "b"), 0, "up to date")
    (work / "b" / "domain.json").unlink()
    assert_clear(gtc("compile", "domains/alfred.gt", "-o", "b"), 0, "compiled:")
    assert (work / "b" / "domain.json").is_file()
    (work / "b" / "taskgraph.json").write_text("{}", encoding="utf-8")  # edited by hand: rebuilt too
    assert_clear(gtc("compile", "domains/alfred.gt", "-o", "b"), 0, "compiled:")


def test_compile_replaces_its_own_build_but_keeps_nothing_else(work: Path, gtc):
    assert gtc("compile", "domains/alfred.gt", "-o", "b").code == 0
    assert_clear(gtc("compile", "domains/alfred.gt", "-o", "b", "--force"), 0, "compiled:")
    (work / "b" / "mine.txt").write_text("keep me", encoding="utf-8")
    before = snapshot(work)
    assert_clear(gtc("compile", "domains/alfred.gt", "-o", "b", "--force"), 2, "did not write")
    assert changed(before, snapshot(work)) == []


def _dead_pid() -> int:
    pid = 999_999
    while True:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return pid
        pid -= 1


def test_leftovers_of_killed_compiles_are_removed(work: Path, gtc):
    dead = _dead_pid()
    for suffix in ("tmp", "old"):
        stale = work / f".b.{suffix}-{dead}-abcd1234"
        stale.mkdir()
        (stale / "domain.json").write_text("{}", encoding="utf-8")
    alive = work / f".b.tmp-{os.getpid()}-00000000"  # a running process's staging dir is left alone
    alive.mkdir()
    assert gtc("compile", "domains/alfred.gt", "-o", "b").code == 0
    left = sorted(p.name for p in work.iterdir() if p.name.startswith(".b."))
    assert left == [alive.name]


def test_a_build_set_aside_by_a_kill_is_put_back(work: Path, gtc):
    from compiler.atomic import clean_stale

    assert gtc("compile", "domains/alfred.gt", "-o", "b").code == 0
    aside = work / f".b.old-{_dead_pid()}-abcd1234"
    (work / "b").rename(aside)  # killed after moving the old build away, before the new one was in place
    clean_stale(work / "b")
    assert (work / "b" / "manifest.json").is_file() and not aside.exists()


def test_sigkilled_compile_leaves_no_partial_build(work: Path):
    import signal
    import subprocess
    import sys


    env = {**os.environ, "PYTHONPATH": str(REPO)}
    for delay in (0.3, 0.6, 0.9):
        proc = subprocess.Popen([sys.executable, "-m", "compiler.cli", "compile", "domains/alfred.gt", "-o", "k",
                                 "--force"], cwd=work, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        k = work / "k"
        assert not k.exists() or (k / "manifest.json").is_file()  # all or nothing
    assert_clear(spawn("compiler.cli", ["compile", "domains/alfred.gt", "-o", "k"], work), 0, "")
    assert not [p for p in work.iterdir() if p.name.startswith(".k.")]


def test_fmt_keeps_the_file_mode(work: Path, gtc):
    path = work / "u.gt"
    path.write_text(TINY.replace("init ready", "init    ready"), encoding="utf-8")
    path.chmod(0o640)
    assert_clear(gtc("fmt", "u.gt"), 0, "formatted u.gt")
    assert path.stat().st_mode & 0o777 == 0o640 and "init ready" in path.read_text(encoding="utf-8")
    assert not [p for p in work.iterdir() if p.name.startswith(".u.gt")]


@pytest.mark.parametrize("kind", ["comments", "broken"])
def test_check_is_linear_on_big_hostile_files(work: Path, kind: str):
    """2 MB of comments took 26 s and 2,000 broken declarations 4.3 s before the fix (quadratic)."""
    from compiler import check_file

    if kind == "comments":
        text = TINY + "// a comment line with some words in it\n" * 50_000
    else:
        text = TINY + "".join(f'subtask B{i}( "never closed" {{\n  pre ready\n' for i in range(2000))
    (work / "h.gt").write_text(text, encoding="utf-8")
    t0 = time.process_time()
    _, diags, _ = check_file(work / "h.gt")
    assert time.process_time() - t0 < 3.0
    assert kind == "comments" or len(diags) == 2000


@pytest.mark.parametrize("argv,code,fragment", [
    (["check", "b.gt"], 2, "binary file"),
    (["compile", "domains/alfred.gt", "-o", "domains"], 2, "not a gtc build"),
    (["check", "--format", "xml", "x.gt"], 2, "invalid choice"),
])
def test_real_process_exit_codes(work: Path, argv, code, fragment):
    (work / "b.gt").write_bytes(b"\x00\x01")
    before = snapshot(work)
    assert_clear(spawn("compiler.cli", argv, work), code, fragment)
    assert changed(before, snapshot(work)) == []


def test_an_up_to_date_build_with_a_user_file_is_left_as_it_is(work: Path, gtc):
    assert gtc("compile", "domains/alfred.gt", "-o", "b").code == 0
    (work / "b" / "mine.txt").write_text("keep me", encoding="utf-8")
    before = snapshot(work)
    assert_clear(gtc("compile", "domains/alfred.gt", "-o", "b"), 0, "up to date")  # nothing to write
    assert changed(before, snapshot(work)) == []
