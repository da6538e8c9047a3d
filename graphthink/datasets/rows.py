"""The dataset row (one task in one scene) and its JSONL file format; writes are atomic."""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, field_validator

from compiler.atomic import write_chunks
from graphthink.plan import Step
from graphthink.simulate import GoalAtom
from gtdomain.ir import Domain


class DatasetError(ValueError):
    """A dataset file that cannot be read: `path:line: message`."""


class GoalSpec(BaseModel):
    """One goal atom of a row, as GoalAtom.to_json() writes it."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True)

    predicate: str = Field(min_length=1)
    args: list[str]
    count: int = Field(default=1, ge=1)
    positive: bool = True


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
    # atoms that hold at the start beyond the scene's objects (VirtualHome: plugged devices, the agent's posture);
    # what the planner is given as its extra state, and what simulating the goal starts from
    initial: list[list[str]] = []

    @field_validator("goal")
    @classmethod
    def _goal_atoms_valid(cls, goal: list[dict]) -> list[dict]:
        for g in goal:
            GoalSpec.model_validate(g)
        return goal

    def plan_steps(self) -> list[Step]:
        return [Step.parse(s) for s in self.gt_plan]  # type: ignore[misc]

    def goal_atoms(self) -> list[GoalAtom]:
        return [GoalAtom.from_json(g) for g in self.goal]

    def initial_atoms(self) -> tuple[tuple[str, ...], ...]:
        return tuple(tuple(a) for a in self.initial)


def write_rows(path: str | Path, rows: Iterable[Row]) -> int:
    """Write rows as JSONL, streamed into a temporary file renamed into place; returns the number written."""
    count = 0

    def lines():
        nonlocal count
        for row in rows:
            count += 1
            yield row.model_dump_json() + "\n"

    write_chunks(path, lines())
    return count


def output_problem(out: str | Path, source: str | Path) -> str | None:
    """Why rows read from `source` cannot be written to `out` (it is `source`, or a directory), or None."""
    if Path(out).resolve() == Path(source).resolve():
        return f"{out}: the output would replace the input; name another file"
    if Path(out).is_dir():
        return f"{out}: is a directory; name the output file"
    return None


def read_rows(path: str | Path) -> list[Row]:
    """Read a JSONL dataset; raises DatasetError naming the file and line of the first bad row."""
    path = Path(path)
    if not path.is_file():
        raise DatasetError(f"{path}: no such dataset file")
    rows = []
    with path.open("rb") as f:
        for i, raw in enumerate(f, 1):
            try:
                line = raw.decode("utf-8")
            except UnicodeDecodeError:
                raise DatasetError(f"{path}:{i}: not UTF-8 text (a JSONL dataset was expected)") from None
            if not line.strip():
                continue
            try:
                data = json.loads(line)
            except json.JSONDecodeError as err:
                found = line.strip()[:40]
                raise DatasetError(f"{path}:{i}:{err.colno}: expected one JSON object per line (a JSONL dataset), "
                                   f"found {found!r} ({err.msg})") from None
            try:
                rows.append(Row.model_validate(data))
            except ValueError as err:
                raise DatasetError(f"{path}:{i}: {_first_error(err)}") from None
    return rows


def check_rows(domain: Domain, rows: Iterable[Row], path: str | Path) -> None:
    """Rows must fit `domain`: known task type, goal predicates of the right arity, known plan subtasks."""
    arity = {p.name: len(p.params) for p in domain.predicates}
    for i, row in enumerate(rows, 1):
        where = f"{path}: row {i} ({row.id})"
        if row.task_type not in domain.task_by_name:
            raise DatasetError(f"{where}: task type '{row.task_type}' is not in domain {domain.name}")
        for g in row.goal:
            name, n = g["predicate"], len(g["args"])
            if name not in arity:
                raise DatasetError(f"{where}: goal predicate '{name}' is not in domain {domain.name}")
            if n != arity[name]:
                raise DatasetError(f"{where}: goal {name}({', '.join(g['args'])}) has {n} argument(s); "
                                   f"'{name}' takes {arity[name]}")
        for step in row.gt_plan:
            parsed = Step.parse(step)
            if parsed is None or parsed.action not in domain.subtask_by_name:
                raise DatasetError(f"{where}: gt_plan step '{step}' is not a subtask of domain {domain.name}")


def _first_error(err: Exception) -> str:
    errors = getattr(err, "errors", None)
    if callable(errors):
        e = errors()[0]
        return f"{'.'.join(str(x) for x in e['loc']) or 'row'}: {e['msg']}"
    return str(err).splitlines()[0]
