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
    code = ("import sys, gtdomain.ir, graphthink.simulate, graphthink.planner.verify; "
            "sys.exit(1 if 'lark' in sys.modules or 'compiler.loader' in sys.modules else 0)")
    assert subprocess.run([sys.executable, "-c", code], timeout=120).returncode == 0


def test_the_ir_stores_its_start_set_and_checks_references(tmp_path):
    import json

    import pytest
    from pydantic import ValidationError

    from compiler import compile_file
    from compiler.taskgraph import start_nodes
    from gtdomain.ir import IR_SCHEMA_VERSION, Domain

    domain = compile_file(Path(__file__).resolve().parents[2] / "domains" / "alfred.gt")
    assert domain.schema_version == IR_SCHEMA_VERSION and list(domain.start_subtasks) == start_nodes(domain)
    data = json.loads(domain.to_json())
    assert Domain.model_validate(data).start_subtasks == domain.start_subtasks
    with pytest.raises(ValidationError, match="start_subtasks"):  # a schema 1.0 IR has no start set
        Domain.model_validate({k: v for k, v in data.items() if k != "start_subtasks"})
    data["edges"][0]["target"] = "Teleport"
    with pytest.raises(ValidationError, match=r"undeclared subtask.*Teleport"):
        Domain.model_validate(data)


def test_init_none_states_an_unknown_start_without_w704(tmp_path):
    src = (BAD / "W704_no_init.gt").read_text()
    stated = tmp_path / "init_none.gt"
    stated.write_text(src.replace('predicate holding(x) "holds {x}"', 'init none\npredicate holding(x) "holds {x}"'))
    domain, diags, _ = check_file(stated)
    assert diags == [] and domain.init == () and domain.start_subtasks == ("Pick",)
    _, diags, _ = check_file(BAD / "W704_no_init.gt")
    assert [d.code for d in diags] == ["W704"] and "init none" in diags[0].suggestion
