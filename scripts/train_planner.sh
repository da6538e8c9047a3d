#!/usr/bin/env bash
# Rebuild the shipped planner, models/graphthink-alfred-135m (LoRA adapter over the bundled SmolLM2-135M-Instruct),
# with the recipe of its model card:
#   1. training data from the compiler's generators, train scenes only (written under RUNS/data): ALFRED's train
#      split (7 types, 2,400 tasks), 1,200 tasks composed of 2-3 of those types in the types' own phrasing,
#      2,000 composed of 1-3 types with our own paraphrases for half of the parts, and 2,000 more where half the
#      clauses chain two types on one object (put/clean/heat/cool it into a container, then move the container);
#      the long-horizon set stays unseen;
#   2. one SFT stage (configs/sft_planner.yaml: LoRA r=16, lr 1e-3 cosine over 300 steps of 8 rows, bf16 autocast);
#   3. optional GRPO with the task-graph rewards from the SFT adapter (GRPO_STEPS=20; configs/grpo_planner.yaml);
#      the shipped adapter is the SFT one (model card);
#   4. the adapter, its curves and training facts copied into models/graphthink-alfred-135m/.
# About 50 min on the 2-core CPU of BENCHMARKS.md (+1 min per GRPO step). Usage: bash scripts/train_planner.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-runs/planner}
GT=${GT:-.venv/bin/graphthink}
GRPO_STEPS=${GRPO_STEPS:-0}
export HF_HUB_OFFLINE=1
D=$RUNS/data
mkdir -p "$D"
[ -s $D/alfred_train.jsonl ] || $GT dataset alfred --split train --n 2400 --out $D/alfred_train.jsonl --quiet
[ -s $D/alfred_composed.jsonl ] || $GT dataset composed --n 1200 --parts 2,3 --paraphrase 0 \
    --out $D/alfred_composed.jsonl --quiet
[ -s $D/alfred_composed_v2.jsonl ] || $GT dataset composed --n 2000 --seed 1 --out $D/alfred_composed_v2.jsonl --quiet
[ -s $D/alfred_composed_chain.jsonl ] || $GT dataset composed --n 2000 --seed 2 --chain 0.5 \
    --out $D/alfred_composed_chain.jsonl --quiet
[ -d "$RUNS/sft/adapter" ] || $GT train --config configs/sft_planner.yaml --max-steps 300 \
    --dataset $D/alfred_train.jsonl --dataset $D/alfred_composed.jsonl --dataset $D/alfred_composed_v2.jsonl \
    --dataset $D/alfred_composed_chain.jsonl --output "$RUNS/sft"
FINAL="$RUNS/sft"
if [ "$GRPO_STEPS" -gt 0 ]; then
  [ -d "$RUNS/grpo/adapter" ] || $GT train --config configs/grpo_planner.yaml --max-steps "$GRPO_STEPS" \
      --init-adapter "$RUNS/sft/adapter" --dataset $D/alfred_composed_v2.jsonl --output "$RUNS/grpo"
  FINAL="$RUNS/grpo"
fi
DEST=models/graphthink-alfred-135m
mkdir -p "$DEST"
cp "$FINAL"/adapter/adapter_config.json "$FINAL"/adapter/adapter_model.safetensors "$FINAL"/adapter/graphthink.json "$DEST"/
cp "$RUNS"/sft/loss_curve.png "$DEST"/sft_loss_curve.png
[ ! -f "$RUNS"/grpo/reward_curve.png ] || cp "$RUNS"/grpo/reward_curve.png "$DEST"/grpo_experiment_reward_curve.png
echo "planner written to $DEST ($(du -h "$DEST"/adapter_model.safetensors | cut -f1) adapter)"
