#!/usr/bin/env bash
# The paper's training protocol (issue 12, item 2): SFT on ALFRED's train split only (the 7 types; 2,400 rows,
# the shipped planner's stage-1 train-split file), 150 steps of 8 rows with the shipped planner's first-stage
# config (configs/sft_planner.yaml), then the shipped planner's decoding (state-aware, verification) on the full
# valid_unseen and long sets. About 26 min of training on 2 cores with AMX/AVX512-BF16 (about 60 min on 2 AVX2
# cores), then 10-15 + 20-30 min of evaluation.
set -euo pipefail
cd "$(dirname "$0")/../../.."
GT=${GT:-.venv/bin/graphthink}
R=${R:-runs/trainonly}
OUT=${OUT:-out/trainonly}
export HF_HUB_OFFLINE=1
mkdir -p $R/data $OUT
[ -s $R/data/alfred_train.jsonl ] || $GT dataset alfred --split train --n 2400 --tools first \
    --out $R/data/alfred_train.jsonl --quiet
[ -d $R/sft/adapter ] || $GT train --config configs/sft_planner.yaml --max-steps 150 \
    --dataset $R/data/alfred_train.jsonl --output $R/sft
E="$GT eval --planner llm --model $R/sft/adapter --state-aware --batch-size 48 --threads 2 --quiet"
[ -s $OUT/long/results.json ] || $E --dataset data/generated/long_horizon.jsonl --report $OUT/long
[ -s $OUT/valid_unseen/results.json ] || $E --dataset data/generated/alfred_valid_unseen.jsonl \
    --report $OUT/valid_unseen
