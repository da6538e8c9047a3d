"""Training rows (the datasets' JSONL schema) and the GRPO prompt dataset built from them.

A planner row needs `instruction`, `env_objects` (meta-class -> type names) and `gt_plan` (step texts);
`critical`, `task_type`, `goal` and `id` are used when present (the columns reach the reward functions by name).
A replanner row (`"kind": "replan"`, `graphthink dataset replan`) needs `prompt` and `answer` (texts): SFT only.
With a retrieving prompt (compact_rag) each row is shown the rows most similar to it, its own program left out.
"""

from __future__ import annotations

import json
import random
from itertools import islice
from pathlib import Path
from typing import Any

from graphthink.plan import _step_from
from graphthink.planner.prompting import RETRIEVERS, Example, PromptBuilder, distinct
from gtdomain.ir import Domain

REQUIRED = ("instruction", "env_objects", "gt_plan")
REPLAN_REQUIRED = ("prompt", "answer")


def is_replan_row(row: dict[str, Any]) -> bool:
    return row.get("kind") == "replan"


def _row_problem(row: dict[str, Any]) -> str | None:
    if is_replan_row(row):
        missing = [k for k in REPLAN_REQUIRED if not isinstance(row.get(k), str) or not row[k]]
        return f"replanner row lacks a text {', '.join(missing)}" if missing else None
    missing = [k for k in REQUIRED if k not in row]
    if missing:
        return f"row lacks {', '.join(missing)}"
    if not isinstance(row["env_objects"], dict) or not isinstance(row["gt_plan"], list):
        return "env_objects must be an object and gt_plan a list"
    return None


def load_rows(path: str | Path) -> list[dict[str, Any]]:
    """Read a JSONL dataset; a bad line is a one-line error `file:line:col: ...`."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"dataset not found: {p}")
    rows = []
    with p.open(encoding="utf-8") as fh:
        for n, line in enumerate(fh, 1):
            if not line.strip():
                continue
            try:
                row = json.loads(line)
            except json.JSONDecodeError as err:
                raise ValueError(f"{p}:{n}:{err.colno}: invalid JSON: {err.msg}") from None
            if not isinstance(row, dict):
                raise ValueError(f"{p}:{n}:1: a row must be a JSON object")
            problem = _row_problem(row)
            if problem:
                raise ValueError(f"{p}:{n}:1: {problem}")
            rows.append(row)
    if not rows:
        raise ValueError(f"{p}: the dataset is empty")
    return rows


_BUILDERS: dict[tuple[int, str, bool], tuple[Domain, PromptBuilder]] = {}


def prompt_text(domain: Domain, row: dict[str, Any], strategy: str = "task_graph", one_shot: bool = True,
                examples: list[Example] | None = None) -> str:
    """The planner prompt of a row: the planner's own PromptBuilder (one code path for training and inference);
    `examples` are a retrieving strategy's examples for this row (`retrieved_examples`)."""
    key = (id(domain), strategy, one_shot)
    hit = _BUILDERS.get(key)
    if hit is None or hit[0] is not domain:
        hit = (domain, PromptBuilder(domain, strategy, one_shot=one_shot))
        _BUILDERS[key] = hit
    return hit[1].build(row["instruction"], row["env_objects"], examples)


def row_example(row: dict[str, Any]) -> Example:
    """A row as a retrieval example (instruction and GT plan; the objects are the scene's, not shown)."""
    return Example(row["instruction"], tuple(_step_texts(row["gt_plan"])))


def source_group(row: dict[str, Any]) -> str:
    """The program a row was made from: a VirtualHome train-side row and its swap/reorder variants share one
    (`vh-train-0012-7_1-annotated+swap` -> `7_1`); any other row is its own."""
    from graphthink.datasets.virtualhome_rows import train_row_source

    row_id = str(row.get("id", ""))
    return train_row_source(row_id) or row_id or row["instruction"]


def retrieved_examples(rows: list[dict[str, Any]], k: int, retriever: str = "bm25") -> list[list[Example]]:
    """For each row, the `k` rows most similar to its instruction, one per program (`source_group`) and never its
    own: at inference the planner retrieves from the training rows, which never hold the task itself."""
    corpus = [row_example(r) for r in rows]
    groups = [source_group(r) for r in rows]
    index = RETRIEVERS[retriever](corpus)
    return [[corpus[i] for i in islice(distinct(index.ranked(row["instruction"]), groups.__getitem__, (group,)), k)]
            for row, group in zip(rows, groups, strict=True)]


def _step_texts(items: list[Any]) -> list[str]:
    """Steps as `Action(A, B)` texts (rows may hold them as strings, lists or {action, args} objects)."""
    out = []
    for item in items:
        step = item if isinstance(item, str) else _step_from(item)
        out.append(step if isinstance(step, str) else (step.text() if step else json.dumps(item)))
    return out


def grpo_dataset(domain: Domain, rows: list[dict[str, Any]], strategy: str = "task_graph", one_shot: bool = True,
                 max_rows: int | None = None, seed: int = 0, tokenizer: Any = None, assistant_prefix: str = ""):
    """A datasets.Dataset with the `prompt` and the reward columns (JSON-typed where nested). The prompt is a
    chat message; with `assistant_prefix` it is the chat-templated text (via `tokenizer`) ending in the
    assistant header plus that prefix, so generation continues the prefilled answer."""
    from datasets import Dataset

    rows = list(rows)
    random.Random(seed).shuffle(rows)
    if max_rows is not None:
        rows = rows[:max_rows]
    records = []
    for row in rows:
        messages = [{"role": "user", "content": prompt_text(domain, row, strategy, one_shot)}]
        if assistant_prefix:
            text = tokenizer.apply_chat_template(messages, add_generation_prompt=True, tokenize=False)
            rec: dict[str, Any] = {"prompt": text + assistant_prefix}
        else:
            rec = {"prompt": messages}
        rec["env_objects"] = json.dumps(row["env_objects"], sort_keys=True)
        rec["gt_plan"] = _step_texts(row["gt_plan"])
        rec["critical"] = _step_texts(row["critical"]) if row.get("critical") is not None else None
        rec["task_type"] = row.get("task_type")
        rec["goal"] = json.dumps(row["goal"], sort_keys=True) if row.get("goal") else None  # R_inst mode `goal`
        rec["initial"] = json.dumps(row["initial"]) if row.get("initial") else None  # the goal's starting state
        rec["row_id"] = row.get("id")  # r_sim finds the row's VirtualHome task by it
        records.append(rec)
    for column in ("critical", "goal", "initial", "row_id"):
        if all(r[column] is None for r in records):
            for r in records:
                del r[column]
    return Dataset.from_list(records)
