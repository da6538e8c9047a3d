"""`graphthink dataset skill` on an ALFRED-based domain: alfred_novel.gt's new task types only, on ALFRED's train
scenes only, placements apart from the novel set's; a domain extending no shipped domain is refused."""

from __future__ import annotations

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_rows_of_the_new_types_on_train_scenes(tmp_path):
    from graphthink.cli import main
    from graphthink.datasets.generators import SEED_BASE, split_floor_plans
    from graphthink.domain import load_domain

    out = tmp_path / "skills.jsonl"
    assert main(["dataset", "skill", "--domain", str(ROOT / "domains" / "alfred_novel.gt"), "--n", "12", "--quiet",
                 "--out", str(out)]) == 0
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    base = set(load_domain(ROOT / "domains" / "alfred.gt").task_by_name)
    assert len(rows) == 12
    assert {r["task_type"] for r in rows}.isdisjoint(base) and len({r["task_type"] for r in rows}) >= 9
    assert {r["floor_plan"] for r in rows} <= set(split_floor_plans("train"))
    assert all(r["seed"] >= max(SEED_BASE.values()) + 1 for r in rows)


def test_hold_out_and_foreign_domains_are_refused(tmp_path, capsys):
    from graphthink.cli import main

    out = tmp_path / "x.jsonl"
    assert main(["dataset", "skill", "--domain", str(ROOT / "domains" / "alfred_novel.gt"), "--hold-out", "Egg",
                 "--out", str(out)]) == 2
    assert "--hold-out applies to VirtualHome skills" in capsys.readouterr().err
    foreign = tmp_path / "tiny.gt"
    foreign.write_text('domain tiny "t"\nmetaclass obj "o" = Apple\npredicate held(x) "held"\n'
                       'subtask Grab(o: obj) "grab the {o}" {\n  post held(o)\n}\n', encoding="utf-8")
    assert main(["dataset", "skill", "--domain", str(foreign), "--out", str(out)]) == 2
    assert "extends neither" in capsys.readouterr().err
    assert not out.exists()
