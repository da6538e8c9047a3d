"""Compiled prompt templates: task-graph nodes and edges, baselines, correction prompt, RAG retrieval."""

from __future__ import annotations

import json

import pytest

from compiler.backends.prompt import write_prompt_files
from graphthink.planner.prompting import Example, PromptBuilder, load_examples
from gtdomain.prompts import STRATEGIES, edge_lines, prompt_template, render

ENV = {"obj": ["Apple"], "rec": ["CounterTop"], "mov": [], "spec": ["Microwave"]}


def test_task_graph_prompt_has_every_node_and_edge(alfred_domain):
    text = PromptBuilder(alfred_domain, "task_graph").build("Put a hot apple on the counter.", ENV)
    label = {s.name: s.label for s in alfred_domain.subtasks}
    for s in alfred_domain.subtasks:
        assert f"[{s.label}] {s.signature()}" in text
    listed = set()
    for line in edge_lines(alfred_domain):
        assert line in text
        src, _, dsts = line.partition(" → ")
        listed |= {(src, d) for d in dsts.split(", ")}
    assert listed == {(label[a], label[b]) for a, b in alfred_domain.edge_set}
    assert text.rstrip().endswith("Instruction: Put a hot apple on the counter.")
    assert "obj: Apple" in text and "mov: (none)" in text


def test_baselines_have_no_graph_and_examples_where_expected(alfred_domain):
    texts = {s: PromptBuilder(alfred_domain, s).build("Put an apple on the counter.", ENV) for s in STRATEGIES}
    for s, t in texts.items():
        assert ("Task graph" in t) == (s == "task_graph")
        assert ("Example 1" in t) == (s in ("task_graph", "few_shot", "rag", "compact_rag"))
    assert "step by step" in texts["cot"]


def test_rag_retrieves_similar_training_examples(alfred_domain, tmp_path):
    rows = [{"instruction": "Slice the bread and toast it.", "gt_plan": ["PickupObject(Knife)"]},
            {"instruction": "Put a chilled tomato in the sink.", "gt_plan": ["PickupObject(Tomato)"]},
            {"instruction": "Examine the book under the lamp.", "gt_plan": ["PickupObject(Book)"]}]
    path = tmp_path / "train.jsonl"
    path.write_text("\n".join(json.dumps(r) for r in rows) + "\n")
    examples = load_examples(path)
    assert [e.steps for e in examples][1] == ("PickupObject(Tomato)",)
    text = PromptBuilder(alfred_domain, "rag", examples, k=1).build("Chill a tomato and put it away.", ENV)
    assert "Put a chilled tomato in the sink." in text and "bread" not in text


def test_write_prompt_files_and_strict_rendering(alfred_domain, tmp_path):
    files = write_prompt_files(alfred_domain, tmp_path)
    assert "prompts/task_graph.j2" in files and "prompts/correction.j2" in files
    template = (tmp_path / "prompts/task_graph.j2").read_text()
    assert template == prompt_template(alfred_domain, "task_graph")
    with pytest.raises(Exception, match="instruction"):
        render(template, objects=ENV, examples=[])
    ex = Example("Heat an apple.", ("PickupObject(Apple)", "HeatObject(Apple)"), {"obj": ["Apple"]})
    assert "HeatObject(Apple)" in render(template, objects=ENV, instruction="x", examples=[ex.context()])


@pytest.mark.slow
def test_rag_embedding_retriever_offline(alfred_domain):
    examples = [Example("Slice the bread and toast it.", ("PickupObject(Knife)",)),
                Example("Put a chilled tomato in the sink.", ("PickupObject(Tomato)",)),
                Example("Examine the book under the lamp.", ("PickupObject(Book)",))]
    builder = PromptBuilder(alfred_domain, "rag", examples, k=1, retriever="embedding")
    assert builder.retriever.top("Read a novel by lamplight.", 1)[0].instruction == "Examine the book under the lamp."
