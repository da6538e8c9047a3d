#!/usr/bin/env bash
# Rebuild the shipped planner, models/graphthink-alfred-135m (LoRA adapter over the bundled SmolLM2-135M-Instruct):
#   1. training data from the compiler's generators: ALFRED's train split (7 types, train scenes) and tasks
#      composed of 2-3 of those types (train scenes, our own joins; the long-horizon set stays unseen);
#   2. SFT with TRL's SFTTrainer (configs/sft_cpu.yaml);
#   3. GRPO with the task-graph rewards from the SFT adapter (configs/grpo_planner.yaml);
#   4. the adapter, its curves and training facts copied into models/graphthink-alfred-135m/.
# On the 2-core CPU of BENCHMARKS.md: ~25 min SFT + ~15 min GRPO. Usage: bash scripts/train_planner.sh [RUNS_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-runs}
GT=${GT:-.venv/bin/graphthink}
export HF_HUB_OFFLINE=1
SFT_STEPS=${SFT_STEPS:-90}
GRPO_STEPS=${GRPO_STEPS:-30}
mkdir -p data/generated "$RUNS"
[ -s data/generated/alfred_train.jsonl ] || $GT dataset alfred --split train --n 1200 --out data/generated/alfred_train.jsonl --quiet
[ -s data/generated/alfred_composed.jsonl ] || $GT dataset composed --n 600 --out data/generated/alfred_composed.jsonl --quiet
[ -d "$RUNS/planner-sft/adapter" ] || $GT train --config configs/sft_cpu.yaml --max-steps "$SFT_STEPS" \
    --dataset data/generated/alfred_train.jsonl --dataset data/generated/alfred_composed.jsonl \
    --output "$RUNS/planner-sft"
if [ "$GRPO_STEPS" -gt 0 ]; then
  [ -d "$RUNS/planner-grpo/adapter" ] || $GT train --config configs/grpo_planner.yaml --max-steps "$GRPO_STEPS" \
      --init-adapter "$RUNS/planner-sft/adapter" --dataset data/generated/alfred_composed.jsonl \
      --output "$RUNS/planner-grpo"
  FINAL="$RUNS/planner-grpo"
else
  FINAL="$RUNS/planner-sft"
fi
DEST=models/graphthink-alfred-135m
mkdir -p "$DEST"
cp "$FINAL"/adapter/adapter_config.json "$FINAL"/adapter/adapter_model.safetensors "$FINAL"/adapter/graphthink.json "$DEST"/
cp "$RUNS"/planner-sft/loss_curve.png "$DEST"/sft_loss_curve.png
[ ! -f "$RUNS"/planner-grpo/reward_curve.png ] || cp "$RUNS"/planner-grpo/reward_curve.png "$DEST"/grpo_reward_curve.png
echo "planner written to $DEST ($(du -sh "$DEST"/adapter_model.safetensors | cut -f1) adapter)"
