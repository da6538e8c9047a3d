"""The retrieving prompt (compact_rag): the scene, the most similar solved tasks of other programs, the
instruction; one code path for training (each row leaves its own program out) and inference (the rows ship with
the adapter)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from graphthink.planner.prompting import RETRIEVAL_FILE, Example, PromptBuilder, write_examples
from graphthink.training.data import retrieved_examples, source_group
from graphthink.training.sft import sft_records

ROOT = Path(__file__).resolve().parents[2]
ENV = {"room": ["bathroom", "home_office"], "thing": ["computer", "keyboard", "sink", "soap", "television"]}


def _row(n: int, program: str, kind: str, instruction: str, plan: list[str]) -> dict:
    return {"id": f"vh-train-{n:04d}-{program}-{kind}", "domain": "domains/virtualhome.gt", "instruction": instruction,
            "env_objects": ENV, "gt_plan": plan, "task_type": instruction.split(".")[0].lower()}


@pytest.fixture(scope="module")
def vh():
    from graphthink.domain import load_domain

    return load_domain(ROOT / "domains" / "virtualhome.gt")


@pytest.fixture(scope="module")
def rows():
    wash = ["Walk(bathroom)", "PickUp(soap)", "Wash(soap)"]
    tv = ["Walk(home_office)", "SwitchOn(television)", "Watch(television)"]
    return [_row(0, "1_1", "annotated", "Wash hands. I wash my hands with soap at the sink.", wash),
            _row(1, "1_1", "annotated+reorder", "Wash hands. I wash my hands with soap at the sink.", wash),
            _row(2, "2_1", "annotated", "Wash hands. Soap on my hands, then rinse them at the sink.", wash),
            _row(3, "3_1", "derived", "Watch TV. I switch on the television and watch it.", tv),
            _row(4, "4_1", "annotated", "Watch TV. Television on, sit and watch.", tv)]


def test_a_row_is_shown_other_programs_only_one_row_each(rows):
    shown = retrieved_examples(rows, k=2)
    assert source_group(rows[0]) == source_group(rows[1]) == "1_1" and source_group({"id": "x"}) == "x"
    first = [e.instruction for e in shown[0]]
    assert rows[0]["instruction"] not in first  # its own program (and its reordered twin) never
    assert first[0] == rows[2]["instruction"]  # the most similar other program comes first
    # the two rows of program 1_1 count as one example when another row retrieves
    assert [e.instruction for e in shown[2]].count(rows[0]["instruction"]) == 1
    assert all(len(s) == 2 for s in shown)


def test_the_prompt_puts_the_scene_first_then_the_examples_then_the_instruction(vh):
    ex = [Example("Watch TV. I watch the television.", ("Walk(home_office)", "Watch(television)"), {"thing": ["x"]})]
    text = PromptBuilder(vh, "compact_rag", ex, k=1).build("Watch TV. Turn it on.", ENV)
    scene, similar, instruction = text.index("thing: "), text.index("Similar solved tasks:"), \
        text.rindex("Instruction: Watch TV. Turn it on.")
    assert scene < similar < text.index("Example 1:") < instruction
    assert '"Watch(television)"' in text and "thing: x" not in text  # an example's own objects are not shown
    given = [Example("Wash hands. Soap.", ("PickUp(soap)",))]  # given examples replace the retrieved ones
    replaced = PromptBuilder(vh, "compact_rag", ex, k=1).build("Watch TV. Turn it on.", ENV, given)
    assert "Wash hands. Soap." in replaced and "I watch the television" not in replaced
    # the scene block is the compact prompt's, so prompts of one scene share their prefix
    compact = PromptBuilder(vh, "compact").build("Watch TV. Turn it on.", ENV)
    assert text[:similar] == compact[:compact.index("Instruction:")]


def test_sft_rows_are_prompted_with_their_retrieved_examples(vh, rows):
    records = {r["prompt"][0]["content"].rsplit("Instruction: ", 1)[1].strip(): r
               for r in sft_records(vh, rows[2:], "compact_rag", examples_k=1)}
    prompt = records[rows[3]["instruction"]]["prompt"][0]["content"]
    assert rows[4]["instruction"] in prompt and prompt.count("Example ") == 1
    assert json.loads(records[rows[3]["instruction"]]["completion"][0]["content"].split("<answer>")[1]
                      .split("</answer>")[0])["high_level"] == rows[3]["gt_plan"]
    plain = sft_records(vh, rows[2:], "compact")
    assert all("Similar solved tasks" not in r["prompt"][0]["content"] for r in plain)


def test_an_adapter_trained_on_compact_rag_retrieves_from_its_own_rows(tmp_path):
    from graphthink.models import card_count, default_strategy, retrieval_rows

    adapter = tmp_path / "adapter"
    adapter.mkdir()
    assert retrieval_rows(str(adapter)) is None and retrieval_rows("base") is None
    (adapter / "graphthink.json").write_text(json.dumps({"prompt": "compact_rag", "examples_k": 2, "rerank_k": "x"}))
    write_examples(adapter / RETRIEVAL_FILE, [Example("Wash hands. Soap.", ("PickUp(soap)",))])
    assert default_strategy(str(adapter)) == "compact_rag" and card_count(str(adapter), "examples_k", 3) == 2
    assert card_count(str(adapter), "rerank_k", 0) == 0  # a malformed count is the default
    assert retrieval_rows(str(adapter)) == [Example("Wash hands. Soap.", ("PickUp(soap)",))]


def test_the_shipped_retrieval_rows_hold_no_test_task():
    """Whatever adapter ships a retrieval file, no VirtualHome test task's instruction or program is in it."""
    from graphthink.datasets.virtualhome import load_tasks, split

    files = sorted((ROOT / "models").glob(f"*/{RETRIEVAL_FILE}"))
    if not files:
        pytest.skip("no shipped adapter retrieves")
    test = split(load_tasks())[1]
    instructions = {t.instruction for t in test}
    for f in files:
        rows = [json.loads(line) for line in f.read_text().splitlines()]
        assert rows and not instructions & {r["instruction"] for r in rows}, f


def test_grpo_refuses_the_retrieving_prompt(tmp_path, rows, capsys):
    from graphthink.cli import main

    data, config = tmp_path / "rows.jsonl", tmp_path / "grpo.yaml"
    data.write_text("".join(json.dumps(r) + "\n" for r in rows), encoding="utf-8")
    config.write_text((ROOT / "configs/cpu_smoke.yaml").read_text() + "\nprompt: compact_rag\n", encoding="utf-8")
    rc = main(["train", "--stage", "grpo", "--config", str(config), "--dataset", str(data),
               "--output", str(tmp_path / "run")])
    err = capsys.readouterr().err
    assert rc != 0 and "compact_rag trains with --stage sft" in err and "Traceback" not in err
    assert not (tmp_path / "run").exists()
