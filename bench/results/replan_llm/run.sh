#!/usr/bin/env bash
# The LLM replanner trained (issue 12, the closed loop with the trained planner; paper 3.3): the shipped planner
# trained further for 32 steps of a 48-step SFT schedule (configs/sft_replanner.yaml) on the rule replanner's
# decisions in closed-loop episodes of 400 train-split rows (`graphthink dataset replan`, noiseless and with
# perception noise 0.3,0.2), beside 400 train-split and 652 composed planner rows as replay, so that one adapter
# plans and replans. Then the closed loop on the first 96 valid_unseen rows with the rule replanner and with the
# new adapter as the LLM replanner, the replanning benchmark set, and the planner alone on the full valid_unseen. About 50 min of training and 45 min of evaluation on 2 AVX2 cores (float32).
set -euo pipefail
cd "$(dirname "$0")/../../.."
GT=${GT:-.venv/bin/graphthink}
PY=${PY:-.venv/bin/python}
R=${R:-runs/replan}
TG=${TG:-runs/tg}   # the planner replay rows: the same files as bench/results/taskgraph_prompt/run.sh's
OUT=${OUT:-out/replan}
VU=data/generated/alfred_valid_unseen.jsonl
export HF_HUB_OFFLINE=1
mkdir -p $R/data $TG/data $OUT data/generated
[ -s $VU ] || $GT dataset alfred --split valid_unseen --out $VU --quiet
[ -s $TG/data/train.jsonl ] || $GT dataset alfred --split train --n 400 --seed 11 --out $TG/data/train.jsonl --quiet
[ -s $TG/data/composed_all.jsonl ] || $GT dataset composed --n 700 --seed 12 --chain 0.6 --fuse 0.5 --double 0.4 \
    --slice 0.5 --cut-first 0.6 --parts 2,3,2,3,1 --out $TG/data/composed_all.jsonl --quiet
[ -s $TG/data/composed.jsonl ] || $PY scripts/select_rows.py $TG/data/composed_all.jsonl $TG/data/composed.jsonl \
    --max-horizon 16
[ -s $R/data/replan.jsonl ] || $GT dataset replan --from $TG/data/train.jsonl --out $R/data/replan.jsonl --quiet
[ -s $R/data/replan_noise.jsonl ] || $GT dataset replan --from $TG/data/train.jsonl --noise 0.3,0.2 --seed 1 \
    --out $R/data/replan_noise.jsonl --quiet
[ -d $R/sft/adapter ] || $GT train --config configs/sft_replanner.yaml --max-steps 48 --stop-after 32 \
    --dataset $R/data/replan.jsonl --dataset $R/data/replan_noise.jsonl \
    --dataset $TG/data/train.jsonl --dataset $TG/data/composed.jsonl --output $R/sft
E="$GT eval --planner llm --state-aware --batch-size 48 --threads 2 --quiet"
L="$E --dataset $VU --n 96 --ablation full"
[ -s $OUT/loop-rule-trained/results.json ] || $L --model $R/sft/adapter --report $OUT/loop-rule-trained
[ -s $OUT/loop-llm-trained/results.json ] || $L --model $R/sft/adapter --replanner llm --constrained \
    --report $OUT/loop-llm-trained
# (the shipped adapter as the LLM replanner equals the rule replanner task for task on all 821 rows: it only keeps;
# bench/results/eval_grpo13/loop-llm/)
[ -s $OUT/replan.md ] || $PY bench/replan.py --n 60 --llm 5 --model $R/sft/adapter --out $OUT/replan.md
[ -s $OUT/VU/results.json ] || $E --model $R/sft/adapter --dataset $VU --report $OUT/VU
