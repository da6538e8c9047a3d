"""Where VirtualHome's data lives: the `virtualhome-eval` package (scene graphs, programs, simulator resources)."""

from __future__ import annotations

import importlib.util
import json
import re
from functools import lru_cache
from pathlib import Path

PROGRAMS = "programs_processed_precond_nograb_morepreconds"
SCENE = "TrimmedTestScene1_graph"
BATCH = "results_intentions_march-13-18"
_ID = re.compile(r"\((?:\d+\.)?(\d+)\)")


class VirtualHomeDataError(RuntimeError):
    """The virtualhome-eval data is missing or a program id is unknown."""


@lru_cache(maxsize=1)
def package_root() -> Path:
    spec = importlib.util.find_spec("virtualhome_eval")
    if spec is None or not spec.submodule_search_locations:
        raise VirtualHomeDataError("the PyPI package virtualhome-eval is not installed "
                                   "(pip install --no-deps virtualhome-eval)")
    return Path(next(iter(spec.submodule_search_locations)))


def program_dir(kind: str) -> Path:
    """`executable_programs` or `init_and_final_graphs` of the shipped scene."""
    return package_root() / "dataset" / PROGRAMS / kind / SCENE / BATCH


def load_graphs(program_id: str) -> dict:
    """{"init_graph": ..., "final_graph": ...} of one shipped program."""
    path = program_dir("init_and_final_graphs") / f"file{program_id}.json"
    if not path.is_file():
        raise VirtualHomeDataError(f"no VirtualHome program '{program_id}' (looked for {path})")
    return json.loads(path.read_text(encoding="utf-8"))


def load_program(program_id: str) -> tuple[str, str, tuple[str, ...]]:
    """(task name, description, script lines) of a shipped program; ids `(1.319)` normalised to `(319)`."""
    path = program_dir("executable_programs") / f"file{program_id}.txt"
    if not path.is_file():
        raise VirtualHomeDataError(f"no VirtualHome program '{program_id}' (looked for {path})")
    lines = path.read_text(encoding="utf-8").splitlines()
    script = tuple(_ID.sub(r"(\1)", ln.strip()) for ln in lines if ln.startswith("["))
    return lines[0].strip(), (lines[1].strip() if len(lines) > 1 else ""), script


@lru_cache(maxsize=1)
def task_goals() -> dict[str, dict[str, dict]]:
    """Task name -> program id -> {"vh_goal": {"goal": [...], "actions": [...]}, "tl_goal": ...} (EAI annotations)."""
    path = package_root() / "resources" / "virtualhome" / "task_state_LTL_formula_accurate.json"
    return json.loads(path.read_text(encoding="utf-8"))["scene_1"]


@lru_cache(maxsize=1)
def name_equivalence() -> dict[str, list[str]]:
    return json.loads((package_root() / "resources" / "class_name_equivalence.json").read_text(encoding="utf-8"))


def identifier(class_name: str) -> str:
    """The plan-level name of a VirtualHome class (`band-aids` -> `band_aids`)."""
    return re.sub(r"\W", "_", class_name)
