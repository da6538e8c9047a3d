#!/usr/bin/env bash
# experiment (eighth session, the run as it was): a fourth SFT stage on rows rewritten to slice with Knife
# (bench/results/eval_knife/knife_rows.py); FloorPlan3 has Knife only, every train kitchen ButterKnife + Knife
cd /work/main
source .venv/bin/activate; export HF_HUB_OFFLINE=1

D=runs/planner-v7/data
nice -n -8 graphthink train --config configs/sft_planner_warm.yaml --max-steps 24 --init-adapter models/graphthink-alfred-135m \
  --dataset $D/knife_train.jsonl --dataset $D/knife_composed.jsonl --dataset $D/replay.jsonl --output runs/planner-v7/sft4 > runs/planner-v7/sft4.log 2>&1
A=runs/planner-v7/sft4/adapter
[ -d $A ] || exit 1
ev() { nice -n -8 graphthink eval --planner llm --state-aware --batch-size 48 --threads 2 --quiet "$@"; }
ev --model $A --dataset $D/vu_fp3.jsonl --report out/v7/vu_fp3 > runs/planner-v7/e1.log 2>&1
ev --model $A --dataset $D/long_knife.jsonl --report out/v7/long_knife > runs/planner-v7/e2.log 2>&1
ev --model $A --dataset data/generated/alfred_valid_unseen.jsonl --n 200 --report out/v7/vu200 > runs/planner-v7/e3.log 2>&1
ev --model $A --dataset data/generated/long_horizon.jsonl --n 192 --report out/v7/long192 > runs/planner-v7/e4.log 2>&1
