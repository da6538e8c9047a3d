"""Fixtures of the hostile-input suite (helpers: hostile_helpers.py)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from hostile_helpers import REPO, call


@pytest.fixture
def work(tmp_path: Path, monkeypatch) -> Path:
    """A user's directory: a copy of domains/ and examples/, and a notes file that nothing may touch."""
    shutil.copytree(REPO / "domains", tmp_path / "domains")
    shutil.copytree(REPO / "examples", tmp_path / "examples")
    (tmp_path / "notes.txt").write_text("my notes\n", encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.fixture
def gtc(capsys):
    from compiler.cli import main

    return lambda *argv: call(main, list(argv), capsys)


@pytest.fixture
def gt(capsys):
    from graphthink.cli import main

    return lambda *argv: call(main, list(argv), capsys)
