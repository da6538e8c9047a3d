"""Semantic checks report the error that is there and no other; the IR imports without the parser."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from compiler import check_file

BAD = Path(__file__).resolve().parents[1] / "fixtures" / "bad"


def test_misspelt_predicate_is_one_e102_not_a_false_e104():
    _, diags, _ = check_file(BAD / "E102_undefined_predicate.gt")
    assert [d.code for d in diags] == ["E102"], [f"{d.code}: {d.message}" for d in diags]


def test_importing_the_ir_does_not_import_the_parser():
    code = ("import sys, compiler.ir, graphthink.simulate, graphthink.planner.verify; "
            "sys.exit(1 if 'lark' in sys.modules or 'compiler.loader' in sys.modules else 0)")
    assert subprocess.run([sys.executable, "-c", code], timeout=120).returncode == 0
