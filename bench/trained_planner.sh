#!/usr/bin/env bash
# The shipped planner on the full evaluation sets (bench/results/trained_planner.md): state-aware constrained
# decoding + verification, compact prompt, bf16 weights (auto), 48 tasks per batched generation, 2 torch threads.
# Usage: bash bench/trained_planner.sh [OUT_DIR]   (the sets come from `graphthink dataset ...`, docs/datasets.md)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/trained}
GT=${GT:-.venv/bin/graphthink}
export HF_HUB_OFFLINE=1
run() { local name=$1; shift; $GT eval --planner llm --state-aware --batch-size 48 --threads 2 --quiet --report "$OUT/$name" "$@"; }
run valid_unseen --dataset data/generated/alfred_valid_unseen.jsonl
run long --dataset data/generated/long_horizon.jsonl
run novel --dataset data/generated/novel.jsonl
run valid_seen --dataset data/generated/alfred_valid_seen.jsonl --n 200
