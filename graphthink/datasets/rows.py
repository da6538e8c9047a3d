"""The dataset row (one task in one scene) and its JSONL file format; writes are atomic."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterable
from pathlib import Path

from pydantic import BaseModel, ConfigDict

from graphthink.plan import Step
from graphthink.simulate import GoalAtom


class DatasetError(ValueError):
    """A dataset file that cannot be read: `path:line: message`."""


class Row(BaseModel):
    """One task: instruction, scene objects per meta-class, GT plan and what success means."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    id: str
    domain: str  # the .gt file (relative to the repo) that defines task_type
    task_type: str
    floor_plan: str
    seed: int  # object placement of the world (AlfredWorld.from_floor_plan(floor_plan, seed))
    instruction: str
    env_objects: dict[str, list[str]]
    gt_plan: list[str]
    critical: list[str]
    goal: list[dict]  # GoalAtom.to_json(): predicate, args, count, positive
    horizon: int
    task_args: dict[str, str]

    def plan_steps(self) -> list[Step]:
        return [Step.parse(s) for s in self.gt_plan]  # type: ignore[misc]

    def goal_atoms(self) -> list[GoalAtom]:
        return [GoalAtom.from_json(g) for g in self.goal]


def write_rows(path: str | Path, rows: Iterable[Row]) -> int:
    """Write rows as JSONL through a temporary file renamed into place; returns the number written."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    n = 0
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            for row in rows:
                f.write(row.model_dump_json() + "\n")
                n += 1
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return n


def read_rows(path: str | Path) -> list[Row]:
    """Read a JSONL dataset; raises DatasetError naming the file and line of the first bad row."""
    path = Path(path)
    if not path.is_file():
        raise DatasetError(f"{path}: no such dataset file")
    rows = []
    with path.open(encoding="utf-8") as f:
        for i, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                rows.append(Row.model_validate(json.loads(line)))
            except (json.JSONDecodeError, ValueError) as err:
                msg = str(err).splitlines()[0] if isinstance(err, json.JSONDecodeError) else _first_error(err)
                raise DatasetError(f"{path}:{i}: {msg}") from None
    return rows


def _first_error(err: Exception) -> str:
    errors = getattr(err, "errors", None)
    if callable(errors):
        e = errors()[0]
        return f"{'.'.join(str(x) for x in e['loc']) or 'row'}: {e['msg']}"
    return str(err).splitlines()[0]
