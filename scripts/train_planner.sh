#!/usr/bin/env bash
# Rebuild the shipped planner, models/graphthink-alfred-135m (LoRA adapter over the bundled SmolLM2-135M-Instruct),
# with the recipe of its model card:
#   1. training data from the compiler's generators, train scenes only: ALFRED's train split (7 types) and tasks
#      composed of 2-3 of those types (stage 1), then 1-3 types with our own paraphrases for half of the parts
#      (stage 2); the long-horizon set stays unseen;
#   2. SFT stage 1 (configs/sft_cpu.yaml: lr 1e-3 cosine over 90 steps, ended after 71) and stage 2
#      (configs/sft_cpu_warm.yaml, warm from stage 1: lr 5e-4 cosine over 60 steps, ended after 23);
#   3. optional GRPO with the task-graph rewards from the SFT adapter (GRPO_STEPS=20; configs/grpo_planner.yaml).
#      The shipped adapter is the SFT one: 20 GRPO steps did not move success (model card);
#   4. the adapter, its curves and training facts copied into models/graphthink-alfred-135m/.
# About 35 min on the 2-core CPU of BENCHMARKS.md (+18 min with GRPO). Usage: bash scripts/train_planner.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-runs/planner}
GT=${GT:-.venv/bin/graphthink}
GRPO_STEPS=${GRPO_STEPS:-0}
export HF_HUB_OFFLINE=1
D=data/generated
mkdir -p "$D" "$RUNS"
[ -s $D/alfred_train.jsonl ] || $GT dataset alfred --split train --n 1200 --out $D/alfred_train.jsonl --quiet
[ -s $D/alfred_composed.jsonl ] || $GT dataset composed --n 600 --parts 2,3 --paraphrase 0 \
    --out $D/alfred_composed.jsonl --quiet
[ -s $D/alfred_composed_v2.jsonl ] || $GT dataset composed --n 1200 --seed 1 --out $D/alfred_composed_v2.jsonl --quiet
[ -d "$RUNS/sft-1/adapter" ] || $GT train --config configs/sft_cpu.yaml --max-steps 90 --stop-after 71 \
    --dataset $D/alfred_train.jsonl --dataset $D/alfred_composed.jsonl --output "$RUNS/sft-1"
[ -d "$RUNS/sft-2/adapter" ] || $GT train --config configs/sft_cpu_warm.yaml --max-steps 60 --stop-after 23 \
    --init-adapter "$RUNS/sft-1/adapter" --dataset $D/alfred_train.jsonl --dataset $D/alfred_composed_v2.jsonl \
    --output "$RUNS/sft-2"
FINAL="$RUNS/sft-2"
if [ "$GRPO_STEPS" -gt 0 ]; then
  [ -d "$RUNS/grpo/adapter" ] || $GT train --config configs/grpo_planner.yaml --max-steps "$GRPO_STEPS" \
      --init-adapter "$RUNS/sft-2/adapter" --dataset $D/alfred_composed_v2.jsonl --output "$RUNS/grpo"
  FINAL="$RUNS/grpo"
fi
DEST=models/graphthink-alfred-135m
mkdir -p "$DEST"
cp "$FINAL"/adapter/adapter_config.json "$FINAL"/adapter/adapter_model.safetensors "$FINAL"/adapter/graphthink.json "$DEST"/
cp "$RUNS"/sft-1/loss_curve.png "$DEST"/sft_stage1_loss_curve.png
cp "$RUNS"/sft-2/loss_curve.png "$DEST"/sft_stage2_loss_curve.png
[ ! -f "$RUNS"/grpo/reward_curve.png ] || cp "$RUNS"/grpo/reward_curve.png "$DEST"/grpo_experiment_reward_curve.png
echo "planner written to $DEST ($(du -h "$DEST"/adapter_model.safetensors | cut -f1) adapter)"
