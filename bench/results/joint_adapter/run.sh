#!/usr/bin/env bash
# One adapter for ALFRED and VirtualHome (issue 14, item 1): the shipped ALFRED planner trained further on the
# VirtualHome train side (541 rows, twice) beside ALFRED replay rows (train split, chained and long-style composed
# rows), each row prompted in its own domain (`graphthink train` without --domain). Then the three sets it must
# keep or reach: VirtualHome's 105 test tasks, valid_unseen and the long set, each against the domain's shipped
# adapter (bench/compare_runs.py). About 40 min of training on an AMX CPU (80 on AVX2), then the evaluations.
set -euo pipefail
cd "$(dirname "$0")/../../.."
GT=${GT:-.venv/bin/graphthink}
R=${R:-runs/joint}
OUT=${OUT:-out/joint}
export HF_HUB_OFFLINE=1
mkdir -p $R/data
[ -s $R/data/vh_train.jsonl ] || $GT dataset virtualhome --split train --out $R/data/vh_train.jsonl --quiet
[ -s $R/data/alfred_train.jsonl ] || $GT dataset alfred --split train --n 400 --seed 11 --out $R/data/alfred_train.jsonl --quiet
[ -s $R/data/chained.jsonl ] || $GT dataset composed --n 300 --seed 12 --chain 0.5 --out $R/data/chained.jsonl --quiet
[ -s $R/data/long_style.jsonl ] || $GT dataset composed --n 300 --seed 13 --chain 0.6 --fuse 0.5 --double 0.4 \
    --slice 0.7 --cut-first 0.6 --parts 2,3,2,3,1 --out $R/data/long_style.jsonl --quiet
[ -d $R/sft/adapter ] || $GT train --stage sft --config configs/sft_new_skill.yaml \
    --init-adapter models/graphthink-alfred-135m --dataset $R/data/vh_train.jsonl --dataset $R/data/vh_train.jsonl \
    --dataset $R/data/alfred_train.jsonl --dataset $R/data/chained.jsonl --dataset $R/data/long_style.jsonl \
    --max-steps 240 --output $R/sft
E="$GT eval --planner llm --model $R/sft/adapter --state-aware --batch-size 48 --threads 2 --quiet"
[ -s $OUT/vh/results.json ] || $E --env virtualhome --report $OUT/vh
[ -s $OUT/VU/results.json ] || $E --dataset data/generated/alfred_valid_unseen.jsonl --report $OUT/VU
[ -s $OUT/long/results.json ] || $E --dataset data/generated/long_horizon.jsonl --report $OUT/long
