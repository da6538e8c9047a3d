#!/usr/bin/env bash
# The eleventh session's GRPO experiment (bench/results/trained_planner.md, "GRPO with a balanced pool"): the
# tenth session's pool cut both slices in one knife session and GRPO unlearnt the second session; this pool is
# two thirds rows that slice each object in its own knife session (`--cut-first 0`), one third the tenth
# session's one-session failures. Training runs in 20-step chunks; each chunk's adapter is checked on a train-side
# dev set (other seeds, rows the planner solves included) before the next chunk starts.
set -euo pipefail
cd "$(dirname "$0")/../../.."
GT=.venv/bin/graphthink
D=runs/grpo10/data
mkdir -p $D out/grpo10
for s in $(seq 51 62); do
  [ -f $D/c$s.jsonl ] || $GT dataset composed --n 1500 --seed $s --chain 0.6 --fuse 0.5 --double 0.4 --slice 0.3 \
      --cut-first 0 --parts 2 --out $D/c$s.jsonl --quiet
done
# two-slice rows of at most 13 subtasks: seeds 51-60 are pool candidates, 61-62 the dev set; the tenth session's
# pool (runs/grpo9, bench/results/eval_grpo9/pool.sh) gives the one-session rows
.venv/bin/python - <<'PY'
import json
D = "runs/grpo10/data"
def rows(path): return [json.loads(line) for line in open(path)]
def two_slices(r): return sum(s.startswith("SliceObject") for s in r["gt_plan"]) >= 2 and len(r["gt_plan"]) <= 13
def write(name, part):
    with open(f"{D}/{name}.jsonl", "w") as f:
        f.writelines(json.dumps(r) + "\n" for r in part)
cand = [r for s in range(51, 61) for r in rows(f"{D}/c{s}.jsonl") if two_slices(r)]
seen = {r["instruction"] for r in cand}
dev = [r for s in (61, 62) for r in rows(f"{D}/c{s}.jsonl") if two_slices(r) and r["instruction"] not in seen]
hard9 = {r["instruction"] for r in rows("runs/grpo9/data/hard2.jsonl")}
one_session_solved = [r for r in rows("runs/grpo9/data/cand2.jsonl") if r["instruction"] not in hard9
                      and sum(s.startswith("PickupObject(") and "Knife" in s for s in r["gt_plan"]) == 1]
write("cand", cand)
write("dev", dev + one_session_solved[:40])
one_session_failed = [r for f in ("hard", "hard2") for r in rows(f"runs/grpo9/data/{f}.jsonl")
                      if sum(s.startswith("PickupObject(") and "Knife" in s for s in r["gt_plan"]) == 1
                      and sum(s.startswith("SliceObject") for s in r["gt_plan"]) >= 2]
write("one_session", one_session_failed[::2])
PY
POOL=".venv/bin/python scripts/grpo_hard_pool.py"
[ -f $D/hard.jsonl ] || $POOL $D/cand.jsonl $D/hard.jsonl --max-horizon 13
cat $D/hard.jsonl $D/one_session.jsonl > $D/pool.jsonl
# the dev check: how many dev rows each adapter plans wrong (the shipped planner first)
[ -f out/grpo10/dev-0.jsonl ] || $POOL $D/dev.jsonl out/grpo10/dev-0.jsonl
# first run: the paper's two-stage R_inst (GT match 1.0, critical coverage 0.5), 20 steps, then the dev check
if [ ! -f out/grpo10/dev-20-two_stage.jsonl ]; then
  $GT train --config bench/results/eval_grpo10/grpo.yaml --init-adapter models/graphthink-alfred-135m \
      --dataset $D/pool.jsonl --output runs/grpo10/grpo-two_stage --stop-after 20
  rm -rf runs/grpo10/adapter-two_stage-20 && cp -r runs/grpo10/grpo-two_stage/adapter runs/grpo10/adapter-two_stage-20
  $POOL $D/dev.jsonl out/grpo10/dev-20-two_stage.jsonl --model runs/grpo10/adapter-two_stage-20
fi
# second run: R_inst mode `goal` (a plan reaching the row's goal scores 1.0 too), 20-step chunks, a dev check each
for step in 20 40 60; do
  [ -f out/grpo10/dev-$step.jsonl ] && continue
  if [ $step = 20 ]; then R=""; else R="--resume"; fi
  $GT train --config bench/results/eval_grpo10/grpo_goal.yaml --init-adapter models/graphthink-alfred-135m \
      --dataset $D/pool.jsonl --output runs/grpo10/grpo --stop-after $step $R
  rm -rf runs/grpo10/adapter-$step && cp -r runs/grpo10/grpo/adapter runs/grpo10/adapter-$step
  $POOL $D/dev.jsonl out/grpo10/dev-$step.jsonl --model runs/grpo10/adapter-$step
  [ -f runs/grpo10/STOP ] && break   # touch it to end after this chunk
done
# the adapter with the fewest dev failures (the earliest of equals), on the tenth session's before/after rows
best=$(for f in out/grpo10/dev-[0-9]*.jsonl; do s=${f##*dev-}; echo "$(wc -l < $f) ${s%.jsonl}"; done | grep -v ' 0$' \
       | sort -n -k1,1 -k2,2 | head -1 | cut -d' ' -f2)
echo "best dev checkpoint: step $best"
E="eval --planner llm --state-aware --batch-size 48 --threads 2 --quiet"
$GT $E --model runs/grpo10/adapter-$best --dataset data/generated/long_horizon.jsonl --n 192 --report out/grpo10/after-long192
$GT $E --model runs/grpo10/adapter-$best --dataset data/generated/long_two_slices.jsonl --report out/grpo10/after-two
