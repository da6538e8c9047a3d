#!/usr/bin/env bash
# The tenth session's GRPO experiment (bench/results/trained_planner.md, "GRPO on two-slice failures"): candidates
# that slice two objects, the shipped planner's failures among them as the pool, 60 GRPO steps, before/after.
set -euo pipefail
cd "$(dirname "$0")/../../.."
# the planner shipped then: SFT stage 3 (since the twelfth session the shipped planner is GRPO run 3 of
# bench/results/eval_grpo10 on top of it; `GRPO_STEPS=0 bash scripts/train_planner.sh` rebuilds stage 3 alone)
SFT3=${SFT3:-runs/planner/sft3/adapter}
GT=.venv/bin/graphthink
D=runs/grpo9/data
mkdir -p $D out/grpo9
for s in 41 42 43; do
  $GT dataset composed --n 1500 --seed $s --chain 0.6 --fuse 0.5 --double 0.4 --slice 0.7 --cut-first 0.6 --parts 2 \
      --out $D/cand_$s.jsonl --quiet
done
# two-slice rows of at most 13 subtasks (seed 41: also its first 120 one-slice rows that say the slicing)
.venv/bin/python - <<'PY'
import json
def rows(s): return [json.loads(l) for l in open(f"runs/grpo9/data/cand_{s}.jsonl")]
def slices(r): return sum(x.startswith("SliceObject") for x in r["gt_plan"])
first = rows(41)
cand = [r for r in first if slices(r) >= 2 and len(r["gt_plan"]) <= 13]
cand += [r for r in first if slices(r) == 1 and len(r["gt_plan"]) <= 13 and "slic" in r["instruction"].lower()][:120]
seen = {r["instruction"] for r in cand}
more = [r for s in (42, 43) for r in rows(s) if slices(r) >= 2 and len(r["gt_plan"]) <= 13 and r["instruction"] not in seen]
for name, part in (("cand", cand), ("cand2", more)):
    with open(f"runs/grpo9/data/{name}.jsonl", "w") as f:
        f.writelines(json.dumps(r) + "\n" for r in part)
PY
.venv/bin/python scripts/grpo_hard_pool.py $D/cand.jsonl $D/hard.jsonl --model $SFT3 --max-horizon 13
.venv/bin/python scripts/grpo_hard_pool.py $D/cand2.jsonl $D/hard2.jsonl --model $SFT3 --max-horizon 13
cat $D/hard.jsonl $D/hard2.jsonl > $D/pool.jsonl
$GT train --config bench/results/eval_grpo10/grpo.yaml --init-adapter $SFT3 --dataset $D/pool.jsonl \
    --output runs/grpo9/grpo
E="eval --planner llm --state-aware --batch-size 48 --threads 2 --quiet"
$GT dataset long --out data/generated/long_horizon.jsonl --quiet
.venv/bin/python -c "
import json
rows = [json.loads(l) for l in open('data/generated/long_horizon.jsonl')][192:]
two = [r for r in rows if sum(s.startswith('SliceObject') for s in r['gt_plan']) >= 2][:120]
open('data/generated/long_two_slices.jsonl', 'w').writelines(json.dumps(r) + '\n' for r in two)"
for m in $SFT3 runs/grpo9/grpo/adapter; do
  tag=$([ "$m" = $SFT3 ] && echo before || echo after)
  $GT $E --model $m --dataset data/generated/long_horizon.jsonl --n 192 --report out/grpo9/$tag-long192
  $GT $E --model $m --dataset data/generated/long_two_slices.jsonl --report out/grpo9/$tag-two
done
