#!/usr/bin/env bash
# Planner ablations and the closed loop with the trained planner (bench/results/trained_planner.md), on the first
# rows of the sets (CPU time): decoding x verification x model, and the paper's Table 1 setting in our world.
# Usage: bash bench/trained_ablations.sh [OUT_DIR] [N]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/ablations}
N=${2:-100}
GT=${GT:-.venv/bin/graphthink}
export HF_HUB_OFFLINE=1
VU=data/generated/alfred_valid_unseen.jsonl
LONG=data/generated/long_horizon.jsonl
ev() { $GT eval --planner llm --batch-size 50 --threads 2 --quiet "$@"; }
for set in VU LONG; do
  ds=${!set}
  ev --dataset $ds --n $N --report "$OUT/$set-free"                       # w/o constrained decoding
  ev --dataset $ds --n $N --constrained --report "$OUT/$set-graph"        # graph-constrained only
  ev --dataset $ds --n $N --state-aware --no-verify --report "$OUT/$set-noverify"   # w/o verification
  ev --dataset $ds --n $N --constrained --model base --report "$OUT/$set-base"      # the untrained base
done
# closed loop (rule replanner, then the LLM replanner on the trained model) on the first N valid_unseen rows
ev --dataset $VU --n $N --state-aware --ablation full,no_replan,no_replan_low,no_replan_high,no_memory \
   --report "$OUT/loop-rule"
# the LLM replanner on the trained model: `ev --dataset $VU --n N --state-aware --ablation full,no_replan
#   --replanner llm --constrained --report "$OUT/loop-llm"` (not run in the session of BENCHMARKS.md: CPU time)
