#!/usr/bin/env bash
# Rebuild the VirtualHome planner, models/graphthink-virtualhome-135m (LoRA adapter over the bundled
# SmolLM2-135M-Instruct), with the recipe of its model card:
#   1. training data: `graphthink dataset virtualhome --split train` (548 rows: the train split's annotated
#      tasks, goals derived in the simulator for the unannotated programs, swap/reorder variants; the 105 test
#      tasks stay unseen; the shipped adapter's 546 were written before the seated-grab grounding let 624_1's
#      derived task reach its goal), written under RUNS/data;
#   2. one SFT stage (configs/sft_virtualhome_cpu.yaml: LoRA r=16, lr 1e-3 cosine over 204 steps of 8 rows = 3
#      epochs, max_length 512, bf16 autocast);
#   3. the adapter, its curve, training facts and training rows (retrieval.jsonl: the solved tasks the planner
#      reranks its plan against, rerank_k 5) copied into models/graphthink-virtualhome-135m/.
# About 50 min on the 2-core CPU of BENCHMARKS.md. Usage: bash scripts/train_virtualhome_planner.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-runs/vh-planner}
GT=${GT:-.venv/bin/graphthink}
export HF_HUB_OFFLINE=1
D=$RUNS/data
mkdir -p "$D"
[ -s $D/vh_train.jsonl ] || $GT dataset virtualhome --split train --out $D/vh_train.jsonl --quiet
[ -d "$RUNS/sft/adapter" ] || $GT train --stage sft --domain domains/virtualhome.gt --dataset $D/vh_train.jsonl \
    --config configs/sft_virtualhome_cpu.yaml --max-steps 204 --output "$RUNS/sft"
DEST=models/graphthink-virtualhome-135m
mkdir -p "$DEST"
cp "$RUNS"/sft/adapter/adapter_config.json "$RUNS"/sft/adapter/adapter_model.safetensors \
    "$RUNS"/sft/adapter/graphthink.json "$RUNS"/sft/adapter/retrieval.jsonl "$DEST"/
cp "$RUNS"/sft/loss_curve.png "$DEST"/sft_loss_curve.png
echo "planner written to $DEST ($(du -h "$DEST"/adapter_model.safetensors | cut -f1) adapter)"
