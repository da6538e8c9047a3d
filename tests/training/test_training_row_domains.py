"""Training rows of several domains: SFT prompts each row in its own domain (as evaluation does) unless `--domain`
names one for all; GRPO, whose rewards check plans against one domain, refuses rows of two."""

from __future__ import annotations

import json

from graphthink.cli import main
from graphthink.domain import load_domain, resource
from graphthink.planner.prompting import PromptBuilder
from graphthink.training.sft import sft_records

VH_ROW = {"id": "vh-0", "domain": "domains/virtualhome.gt", "task_type": "turn_on", "instruction": "Turn on the tv.",
          "env_objects": {"obj": ["remote_control"], "rec": ["sofa", "tv"]}, "gt_plan": ["SwitchOn(tv)"]}


def _prompt(record: dict) -> str:
    return record["prompt"][0]["content"]


def test_each_row_is_prompted_in_its_own_domain(alfred_rows):
    alfred_row = alfred_rows["train"][0]
    records = sft_records(None, [alfred_row, VH_ROW], "compact")
    by_answer = {r["completion"][0]["content"]: _prompt(r) for r in records}
    for row in (alfred_row, VH_ROW):
        own = PromptBuilder(load_domain(resource(row["domain"])), "compact").build(row["instruction"],
                                                                                    row["env_objects"])
        answer = next(a for a in by_answer if row["gt_plan"][0] in a)
        assert by_answer[answer] == own
    names = {load_domain(resource(r["domain"])).name for r in (alfred_row, VH_ROW)}
    assert len(names) == 2 and all(any(n in _prompt(r) for r in records) for n in names)


def test_a_named_domain_prompts_every_row(alfred_rows, alfred_domain):
    records = sft_records(alfred_domain, [alfred_rows["train"][0], VH_ROW], "compact")
    header = f"as {alfred_domain.name} task-graph"
    assert all(header in _prompt(r) for r in records)


def test_grpo_refuses_rows_of_two_domains(tmp_path, alfred_rows, capsys):
    data = tmp_path / "mixed.jsonl"
    data.write_text("\n".join(json.dumps(r) for r in (alfred_rows["train"][0], VH_ROW)) + "\n")
    config = tmp_path / "grpo.json"
    config.write_text(json.dumps({"stage": "grpo", "prompt": "compact"}))
    out = tmp_path / "grpo"
    rc = main(["train", "--config", str(config), "--dataset", str(data), "--output", str(out)])
    err = capsys.readouterr().err
    assert rc != 0 and "one domain" in err and "domains/virtualhome.gt" in err and "--domain" in err
    assert "Traceback" not in err and not out.exists()


def test_sft_row_naming_a_missing_domain_fails_cleanly(tmp_path, alfred_rows, capsys):
    data = tmp_path / "bad.jsonl"
    data.write_text(json.dumps({**alfred_rows["train"][0], "domain": "domains/no_such.gt"}) + "\n")
    config = tmp_path / "sft.json"
    config.write_text(json.dumps({"stage": "sft", "prompt": "compact"}))
    out = tmp_path / "sft"
    rc = main(["train", "--config", str(config), "--dataset", str(data), "--output", str(out)])
    err = capsys.readouterr().err
    assert rc != 0 and "no_such.gt" in err and "Traceback" not in err and not out.exists()
