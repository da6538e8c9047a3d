"""Bootstrap ALFRED rows in the datasets' JSONL schema, for training before the datasets generator lands.

Scenes are alfworld's real floor plans (gen/layouts/FloorPlan*-objects.json: the object types of each of
ALFRED's scenes); task arguments respect ALFRED's affordances and receptacle constraints (gen/constants.py, as
extracted into domains/data/alfred_classes.json); GT plans are the shortest task-graph path reaching the task
goal (gtdomain.prompts.shortest_plan). Split as ALFRED does: valid_unseen = scenes 10, 219, 308, 424.
"""

from __future__ import annotations

import importlib.util
import json
import os
import random
import tempfile
from pathlib import Path
from typing import Any

from graphthink.domain import resource
from gtdomain import prompts
from gtdomain.ir import Domain, TaskType

UNSEEN_SCENES = (10, 219, 308, 424)  # ALFRED's valid_unseen floor plans
CLASSES_FILE = resource("domains/data/alfred_classes.json")


def layouts_dir() -> Path:
    spec = importlib.util.find_spec("alfworld")
    if spec is None or not spec.submodule_search_locations:
        raise FileNotFoundError("alfworld is not installed: its floor-plan layouts are needed")
    return Path(next(iter(spec.submodule_search_locations))) / "gen" / "layouts"


def scenes() -> dict[int, list[str]]:
    """Floor plan number -> object types present (alfworld's layouts)."""
    out = {}
    for f in sorted(layouts_dir().glob("FloorPlan*-objects.json")):
        out[int(f.name[len("FloorPlan"):].split("-")[0])] = json.loads(f.read_text())
    return out


def env_objects(domain: Domain, present: list[str], sliceable: set[str]) -> dict[str, list[str]]:
    members = {m.name: set(m.members) for m in domain.metaclasses}
    names = set(present) | {o + "Sliced" for o in present if o in sliceable}
    return {c: sorted(n for n in names if n in members[c]) for c in prompts.plan_classes(domain)}


def _candidates(task: TaskType, env: dict[str, list[str]], facts: dict) -> list[dict[str, str]]:
    aff, fits = facts["affordances"], facts["receptacle_objects"]
    objs = [o for o in env["obj"] if not o.endswith("Sliced")]
    recs = [r for r in env["rec"] if r in fits] + [m for m in env["mov"]]
    need = {"heat": "Heatable", "cool": "Coolable", "clean": "Cleanable"}
    kind = next((k for k in need if f"_{k}_" in task.name), None)
    if kind:
        objs = [o for o in objs if o in aff[need[kind]]]
    if task.name == "look_at_obj_in_light":
        lamps = [s for s in env["spec"] if s in aff["Toggleable"]]
        return [{"o": o, "s": s} for o in objs for s in lamps]
    if task.name == "pick_and_place_with_movable_recep":
        return [{"o": o, "m": m, "r": r} for o in objs for m in env["mov"] if o in fits.get(m, ())
                for r in env["rec"] if m in fits.get(r, ())]
    return [{"o": o, "r": r} for o in objs for r in recs if o in fits.get(r, ()) and r not in ("Microwave", "Fridge")]


def make_row(domain: Domain, task: TaskType, args: dict[str, str], env: dict[str, list[str]], scene: int,
             rng: random.Random, idx: int) -> dict[str, Any] | None:
    defaults = {p.default for s in domain.subtasks for p in s.params if p.default}
    plan = prompts.shortest_plan(domain, task, args, sorted(set(args.values()) | defaults))
    if plan is None:
        return None
    gt = [f"{n}({', '.join(a)})" for n, a in plan]
    crit = [f"{c.subtask}({', '.join('_' if t.kind == 'any' else t.ground(args) for t in c.args)})"
            for c in task.critical]
    return {"id": f"bootstrap-{scene}-{task.name}-{idx}", "task_type": task.name, "floor_plan": f"FloorPlan{scene}",
            "seed": idx, "instruction": prompts.say(rng.choice(task.templates), args), "task_args": args,
            "env_objects": env, "gt_plan": gt, "critical": crit}


def generate(domain: Domain, per_scene: int = 7, per_unseen_scene: int = 14, seed: int = 0,
             only: set[int] | None = None) -> dict[str, list[dict[str, Any]]]:
    """{'train': rows, 'valid_unseen': rows}: per scene up to `per_scene` tasks (`per_unseen_scene` in the
    unseen scenes), task types in a shuffled round-robin; `only` restricts the floor plans."""
    facts = json.loads(CLASSES_FILE.read_text())
    sliceable = set(facts["affordances"]["Sliceable"])
    rng = random.Random(seed)
    out: dict[str, list[dict[str, Any]]] = {"train": [], "valid_unseen": []}
    for scene, present in scenes().items():
        if only is not None and scene not in only:
            continue
        env = env_objects(domain, present, sliceable)
        split = "valid_unseen" if scene in UNSEEN_SCENES else "train"
        quota = per_unseen_scene if split == "valid_unseen" else per_scene
        made = 0
        tasks = list(domain.tasks)
        rng.shuffle(tasks)
        for i, task in enumerate(tasks * 3):
            cands = _candidates(task, env, facts)
            if not cands or made >= quota:
                continue
            row = make_row(domain, task, rng.choice(cands), env, scene, rng, i)
            if row is not None:
                out[split].append(row)
                made += 1
    return out


def write_jsonl(rows: list[dict[str, Any]], path: str | Path) -> None:
    """Write rows atomically (temp file + rename)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            for row in rows:
                fh.write(json.dumps(row, sort_keys=True) + "\n")
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
