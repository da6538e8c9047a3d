#!/usr/bin/env bash
# Planner ablations and the closed loop with the trained planner (bench/results/trained_planner.md):
# decoding x verification x model on valid_unseen and the long set, and the paper's Table 1 setting in our world
# (rule replanner, then the LLM replanner on the trained model, batched over 48 episodes).
# Usage: bash bench/trained_ablations.sh [OUT_DIR] [N]   (N: the first N rows of each set; default: the full sets)
# Times on 2 cores (full sets): valid_unseen 10-20 min a run, the base about 55 min (avx512_bf16) or 85 min (AVX2,
# seventeenth session); long 25-75 min, the base about 2-2.5 h; the loops 16 min (rule, 5 ablations) and about
# 70 min (LLM, full). A run split over sessions: evaluate slices of the set (head/tail of the JSONL) and join
# them with `python bench/merge_reports.py OUT PART...`.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/ablations}
N=${2:-}
GT=${GT:-.venv/bin/graphthink}
export HF_HUB_OFFLINE=1
VU=data/generated/alfred_valid_unseen.jsonl
LONG=data/generated/long_horizon.jsonl
ev() { $GT eval --planner llm --batch-size 48 --threads 2 --quiet ${N:+--n $N} "$@"; }
for set in VU LONG; do
  ds=${!set}
  ev --dataset $ds --report "$OUT/$set-free"                                    # w/o constrained decoding
  ev --dataset $ds --constrained --report "$OUT/$set-graph"                     # graph-constrained only
  ev --dataset $ds --state-aware --no-verify --report "$OUT/$set-noverify"      # w/o verification
  ev --dataset $ds --constrained --model base --report "$OUT/$set-base"         # the untrained base
done
ev --dataset $VU --state-aware --ablation full,no_replan,no_replan_low,no_replan_high,no_memory \
   --report "$OUT/loop-rule"
ev --dataset $VU --state-aware --ablation full --replanner llm --constrained --report "$OUT/loop-llm"
