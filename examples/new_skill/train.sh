#!/usr/bin/env bash
# Teach the trained VirtualHome planner the new Dress skill, with data from the compiler and the simulator:
#   1. `graphthink dataset skill`: rows of the domain's new task type (get_dressed) over the train programs'
#      scenes, each plan executed in the simulator (the headset held out: the example plans with it);
#   2. a quarter of the VirtualHome train rows as replay (`graphthink dataset virtualhome --split train`);
#   3. SFT from models/graphthink-virtualhome-135m (configs/sft_new_skill.yaml), skill rows seen twice.
# Then: python examples/new_skill/plan_and_run.py --model RUNS/sft/adapter
# Usage: bash examples/new_skill/train.sh [RUNS]   (default runs/new_skill)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUNS=${1:-runs/new_skill}
GT=${GT:-.venv/bin/graphthink}
DOMAIN=examples/new_skill/virtualhome_dress.gt
export HF_HUB_OFFLINE=1
mkdir -p "$RUNS"
[ -s "$RUNS/dress.jsonl" ] || $GT dataset skill --domain $DOMAIN --hold-out headset --out "$RUNS/dress.jsonl"
[ -s "$RUNS/vh_train.jsonl" ] || $GT dataset virtualhome --split train --out "$RUNS/vh_train.jsonl" --quiet
awk 'NR % 4 == 1' "$RUNS/vh_train.jsonl" > "$RUNS/replay.jsonl"
[ -d "$RUNS/sft/adapter" ] || $GT train --stage sft --domain $DOMAIN --config configs/sft_new_skill.yaml \
    --dataset "$RUNS/dress.jsonl" --dataset "$RUNS/dress.jsonl" --dataset "$RUNS/replay.jsonl" --output "$RUNS/sft"
echo "adapter: $RUNS/sft/adapter; plan with it: python examples/new_skill/plan_and_run.py --model $RUNS/sft/adapter"
