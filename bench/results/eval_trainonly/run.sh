#!/usr/bin/env bash
# The paper's training protocol (issue 12, item 2): SFT on ALFRED's train split only (the 7 types; 2,400 rows,
# the shipped planner's stage-1 train-split file), 150 steps of 8 rows with the shipped planner's first-stage
# config (configs/sft_planner.yaml), then the shipped planner's decoding (state-aware, verification) on the full
# valid_unseen and long sets. 30.4 min of training on 2 AVX2 cores in float32 (nineteenth session), then about
# 10 + 20 min of evaluation.
# Then the paper's own remedy for long tasks, still on the train split only: GRPO (configs/grpo_planner.yaml, the
# shipped planner's GRPO settings, 20 steps of 2 prompts x 4 sampled plans) from that adapter over 1,200 fresh
# train-split rows (8.3 min here), evaluated on the same two sets. Not a pool of the rows it plans wrong, as the
# shipped planner's GRPO uses: that adapter failed 4 of the first 672 (scripts/grpo_hard_pool.py, twentieth
# session), too few to train on; sampled at temperature 1.0, a solved prompt's group still differs in reward
# now and then.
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
[ -s $R/data/grpo_candidates.jsonl ] || $GT dataset alfred --split train --n 1200 --seed 3 \
    --out $R/data/grpo_candidates.jsonl --quiet
[ -d $R/grpo/adapter ] || $GT train --config configs/grpo_planner.yaml --max-steps 20 --init-adapter $R/sft/adapter \
    --dataset $R/data/grpo_candidates.jsonl --output $R/grpo
G="$GT eval --planner llm --model $R/grpo/adapter --state-aware --batch-size 48 --threads 2 --quiet"
[ -s $OUT/grpo_long/results.json ] || $G --dataset data/generated/long_horizon.jsonl --report $OUT/grpo_long
[ -s $OUT/grpo_valid_unseen/results.json ] || $G --dataset data/generated/alfred_valid_unseen.jsonl \
    --report $OUT/grpo_valid_unseen
