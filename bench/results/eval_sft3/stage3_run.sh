#!/usr/bin/env bash
# experiment: third SFT stage (slicing said explicitly) from the second stage's adapter
cd /work/main
source .venv/bin/activate; export HF_HUB_OFFLINE=1
D=runs/planner-v6/data
while pgrep -f "runs/grpo7/after.sh" >/dev/null; do sleep 10; done
python -c "
import json,sys
for l in open('$D/composed_slice_all.jsonl'):
    r=json.loads(l)
    if any(s.startswith('SliceObject(') for s in r['gt_plan']) and r['horizon']<=16: sys.stdout.write(l)
" > $D/composed_slice.jsonl
head -n 400 runs/planner-v5/data/alfred_composed_fused.jsonl > $D/replay_fused.jsonl
head -n 300 runs/planner-v5/data/alfred_train_replay.jsonl > $D/replay_train.jsonl
nice -n -8 graphthink train --config configs/sft_planner_warm.yaml --max-steps 64 --init-adapter runs/planner-v5/sft-warm/adapter \
  --dataset $D/composed_slice.jsonl --dataset $D/replay_fused.jsonl --dataset $D/replay_train.jsonl --output runs/planner-v6/sft3 > runs/planner-v6/sft3.log 2>&1
A=runs/planner-v6/sft3/adapter
[ -d $A ] || exit 1
nice -n -8 graphthink eval --planner llm --model $A --state-aware --batch-size 48 --threads 2 --quiet --dataset data/generated/long_horizon.jsonl --n 192 --report out/v6/long192 > runs/planner-v6/eval_long192.log 2>&1
nice -n -8 graphthink eval --planner llm --model $A --state-aware --batch-size 48 --threads 2 --quiet --dataset data/generated/alfred_valid_unseen.jsonl --n 100 --report out/v6/vu100 > runs/planner-v6/eval_vu100.log 2>&1
