#!/usr/bin/env bash
# VirtualHome GRPO experiment (issue 14): the shipped VirtualHome SFT adapter + GRPO on the train rows it plans
# wrong at type level, then the 105 test tasks in the simulator beside the SFT adapter. About 10 min for the pool,
# 20-30 min for 20 steps and 5 min per evaluation on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../../.."
GT=${GT:-.venv/bin/graphthink}
PY=${PY:-.venv/bin/python}
R=${R:-runs/vh-grpo}
export HF_HUB_OFFLINE=1
mkdir -p $R/data
[ -s $R/data/vh_train.jsonl ] || $GT dataset virtualhome --split train --out $R/data/vh_train.jsonl --quiet
[ -s $R/data/pool.jsonl ] || $PY scripts/grpo_hard_pool.py $R/data/vh_train.jsonl $R/data/pool.jsonl \
    --model models/graphthink-virtualhome-135m --max-horizon 24
# INST=goal_share: R_inst credits the share of the goal a plan reaches (the second run)
# CONFIG=configs/grpo_virtualhome_inst.yaml: R_inst weighted 4x (the third run)
INST=${INST:-goal}
CONFIG=${CONFIG:-configs/grpo_virtualhome.yaml}
G=$R/grpo$([ "$INST" = goal ] || echo "-$INST")$([ "$CONFIG" = configs/grpo_virtualhome.yaml ] || echo "-$(basename $CONFIG .yaml)")
[ -d $G/adapter ] || $GT train --config $CONFIG --domain domains/virtualhome.gt \
    --inst-mode $INST --dataset $R/data/pool.jsonl --output $G
$GT eval --env virtualhome --planner llm --model $G/adapter --state-aware --threads 2 \
    --report ${OUT:-out/$(basename $R)-$(basename $G)}
