#!/usr/bin/env bash
# The eleventh session's GRPO experiment (bench/results/trained_planner.md, "GRPO with a balanced pool"): the
# tenth session's pool cut both slices in one knife session and GRPO unlearnt the second session; this pool is
# two thirds rows that slice each object in its own knife session (`--cut-first 0`), one third the tenth
# session's one-session failures. Training runs in 20-step chunks; each chunk's adapter is checked on a train-side
# dev set (other seeds, rows the planner solves included) before the next chunk starts.
set -euo pipefail
cd "$(dirname "$0")/../../.."
# the planner shipped then: SFT stage 3 (since the twelfth session the shipped planner is GRPO run 3 of
# bench/results/eval_grpo10 on top of it; `GRPO_STEPS=0 bash scripts/train_planner.sh` rebuilds stage 3 alone)
SFT3=${SFT3:-runs/planner/sft3/adapter}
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
[ -f $D/hard.jsonl ] || $POOL $D/cand.jsonl $D/hard.jsonl --model $SFT3 --max-horizon 13
cat $D/hard.jsonl $D/one_session.jsonl > $D/pool.jsonl
# the dev check: how many dev rows each adapter plans wrong (the shipped planner first)
[ -f out/grpo10/dev-0.jsonl ] || $POOL $D/dev.jsonl out/grpo10/dev-0.jsonl --model $SFT3
# GRPO from the shipped adapter; after each chunk the adapter is checked on the dev set
# chunk CONFIG NAME STEP: train runs/grpo10/grpo-NAME up to STEP, copy its adapter, count the dev failures
chunk() {
  local cfg=$1 name=$2 step=$3 resume=""
  [ -f out/grpo10/dev-$step-$name.jsonl ] && return 0
  [ "$step" = 20 ] || resume="--resume"
  $GT train --config bench/results/eval_grpo10/$cfg.yaml --init-adapter $SFT3 \
      --dataset $D/pool.jsonl --output runs/grpo10/grpo-$name --stop-after $step $resume
  rm -rf runs/grpo10/adapter-$name-$step && cp -r runs/grpo10/grpo-$name/adapter runs/grpo10/adapter-$name-$step
  $POOL $D/dev.jsonl out/grpo10/dev-$step-$name.jsonl --model runs/grpo10/adapter-$name-$step
}
# 1. the paper's two-stage R_inst (GT match 1.0, critical coverage 0.5), configs/grpo_planner.yaml's settings
chunk grpo two_stage 20
# 2. R_inst mode `goal` (a plan reaching the row's goal scores 1.0 too)
chunk grpo_goal goal 20
# 3. mode `goal`, advantages not scaled by the group's std, half the learning rate; on while the dev set holds
for step in 20 40 60; do
  chunk grpo_flat flat $step
  [ "$(wc -l < out/grpo10/dev-$step-flat.jsonl)" -le "$(wc -l < out/grpo10/dev-0.jsonl)" ] || break
done
# the long set's rows of the tenth session's before/after (its "before" reports: bench/results/eval_grpo9), with
# the 20-step adapters of runs 2 and 3 (run 2: fewest two-session dev failures; run 3: fewest dev failures), and
# both on the full valid_unseen set
[ -f data/generated/long_horizon.jsonl ] || $GT dataset long --out data/generated/long_horizon.jsonl --quiet
[ -f data/generated/alfred_valid_unseen.jsonl ] || $GT dataset alfred --split valid_unseen \
    --out data/generated/alfred_valid_unseen.jsonl --quiet
[ -f data/generated/long_two_slices.jsonl ] || .venv/bin/python -c "
import json
rows = [json.loads(l) for l in open('data/generated/long_horizon.jsonl')][192:]
two = [r for r in rows if sum(s.startswith('SliceObject') for s in r['gt_plan']) >= 2][:120]
open('data/generated/long_two_slices.jsonl', 'w').writelines(json.dumps(r) + '\n' for r in two)"
E="eval --planner llm --state-aware --batch-size 48 --threads 2 --quiet"
for name in goal flat; do
  $GT $E --model runs/grpo10/adapter-$name-20 --dataset data/generated/long_two_slices.jsonl --report out/grpo10/after-$name-two
  $GT $E --model runs/grpo10/adapter-$name-20 --dataset data/generated/long_horizon.jsonl --n 192 \
      --report out/grpo10/after-$name-long192
  $GT $E --model runs/grpo10/adapter-$name-20 --dataset data/generated/alfred_valid_unseen.jsonl \
      --report out/grpo10/after-$name-VU
done
# reward curves of the three runs
.venv/bin/python -c "
from graphthink.training.metrics import plot_rewards
for name, label in (('two_stage', 'two-stage R_inst'), ('goal', 'R_inst mode goal'), ('flat', 'goal, unscaled, lr 5e-5')):
    plot_rewards(f'runs/grpo10/grpo-{name}/metrics.jsonl', f'bench/results/eval_grpo10/reward_curve_{name}.png',
                 title=f'GRPO, balanced pool ({label})')"
