"""Record of the eighth session's knife experiment (not product code): the training rows of a fourth SFT stage.

Every generated slicing plan uses ButterKnife (the plan search takes the first knife of the scene), so the planner
never learnt to slice with Knife and fails every slice task of FloorPlan3, whose only knife is Knife. This takes
the slicing rows of stage 2's train-split replay and the last 300 of stage 3's slicing rows, rewrites ButterKnife
to Knife in the plan, drops ButterKnife from the scene's lists in half of them (seed 8), and keeps the rows whose
rewritten plan still reaches the goal in the semantics. Run from the repository root.
"""

import json
import random
from pathlib import Path

from graphthink.datasets.rows import Row
from graphthink.datasets.world_check import run_in_semantics
from graphthink.domain import load_domain


def swap(row: dict, drop: bool) -> dict | None:
    if not any(s.startswith("SliceObject") and "ButterKnife" in s for s in row["gt_plan"]):
        return None
    r = json.loads(json.dumps(row))
    def fix(s: str) -> str:
        return s.replace("(ButterKnife", "(Knife").replace(", ButterKnife)", ", Knife)")
    r["gt_plan"] = [fix(s) for s in r["gt_plan"]]
    r["critical"] = [fix(s) for s in r.get("critical", [])]
    if drop:
        r["env_objects"] = {c: [n for n in v if n != "ButterKnife"] for c, v in r["env_objects"].items()}
    r["id"] += "-knife" + ("-only" if drop else "")
    return r


rng = random.Random(8)
domain = load_domain()
train = [json.loads(line) for line in Path("runs/planner-v5/data/alfred_train_replay.jsonl").read_text().splitlines()]
sliced = [json.loads(line) for line in Path("runs/planner-v6/data/composed_slice.jsonl").read_text().splitlines()]
for name, rows, cap in (("knife_train", train, None), ("knife_composed", sliced[-300:], 225)):
    out = [x for x in (swap(r, rng.random() < 0.5) for r in rows) if x][:cap]
    kept = [r for r in map(Row.model_validate, out)
            if run_in_semantics(domain, r.env_objects, r.plan_steps(), tuple(r.goal_atoms())).success]
    Path(f"runs/planner-v7/data/{name}.jsonl").write_text("".join(r.model_dump_json() + "\n" for r in kept))
# replay: the first 75 train-split rows that slice nothing, and stage 2's fused rows 400-474
fused = [json.dumps(json.loads(line))
         for line in Path("runs/planner-v5/data/alfred_composed_fused.jsonl").read_text().splitlines()[400:475]]
plain = [json.dumps(r) for r in train if not any(s.startswith("SliceObject") for s in r["gt_plan"])][:75]
Path("runs/planner-v7/data/replay.jsonl").write_text("".join(line + "\n" for line in plain + fused))
# the evaluation subsets: valid_unseen's FloorPlan3 tasks, and the long tasks whose scene's only knife is Knife
vu = Path("data/generated/alfred_valid_unseen.jsonl").read_text().splitlines()
long = Path("data/generated/long_horizon.jsonl").read_text().splitlines()
Path("runs/planner-v7/data/vu_fp3.jsonl").write_text(
    "".join(line + "\n" for line in vu if json.loads(line)["floor_plan"] == "FloorPlan3"))
Path("runs/planner-v7/data/long_knife.jsonl").write_text(
    "".join(line + "\n" for line in long if json.loads(line)["env_objects"].get("knife") == ["Knife"]))
