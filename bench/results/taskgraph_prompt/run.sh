#!/usr/bin/env bash
# The task-graph prompt against the compact one (issue 12, item 1; the paper's "w/o task-graph prompt" ablation
# read the other way: the shipped planner is trained on the compact prompt). The shipped planner trained further
# on the full task-graph prompt (configs/sft_planner_taskgraph.yaml, 60 steps of 8 rows: train-split and composed
# rows of the train scenes, never the evaluation sets), then evaluated with the settings of the shipped planner
# on the full valid_unseen and long sets and on novel (where the task-graph prompt names the new skills).
# About 30 min of training and 10 + 30 + 5 min of evaluation on 2 cores with AMX/AVX512-BF16.
set -euo pipefail
cd "$(dirname "$0")/../../.."
GT=${GT:-.venv/bin/graphthink}
PY=${PY:-.venv/bin/python}
R=${R:-runs/tg}
OUT=${OUT:-out/tg}
export HF_HUB_OFFLINE=1
mkdir -p $R/data $OUT
[ -s $R/data/train.jsonl ] || $GT dataset alfred --split train --n 400 --seed 11 --out $R/data/train.jsonl --quiet
[ -s $R/data/composed_all.jsonl ] || $GT dataset composed --n 700 --seed 12 --chain 0.6 --fuse 0.5 --double 0.4 \
    --slice 0.5 --cut-first 0.6 --parts 2,3,2,3,1 --out $R/data/composed_all.jsonl --quiet
[ -s $R/data/composed.jsonl ] || $PY scripts/select_rows.py $R/data/composed_all.jsonl $R/data/composed.jsonl \
    --max-horizon 16
[ -d $R/sft/adapter ] || $GT train --config configs/sft_planner_taskgraph.yaml --max-steps 60 \
    --dataset $R/data/train.jsonl --dataset $R/data/composed.jsonl --output $R/sft
E="$GT eval --planner llm --model $R/sft/adapter --state-aware --batch-size 48 --threads 2 --quiet"
[ -s $OUT/VU/results.json ] || $E --dataset data/generated/alfred_valid_unseen.jsonl --report $OUT/VU
[ -s $OUT/long/results.json ] || $E --dataset data/generated/long_horizon.jsonl --report $OUT/long
[ -s $OUT/novel/results.json ] || $E --dataset data/generated/novel.jsonl --report $OUT/novel
