#!/usr/bin/env bash
# The closed loop with the LLM replanner (the shipped model deciding KEEP/REVISE, batched over 48 episodes) under
# the ablations that call a replanner and were not yet run with it: w/o low-level replanning, w/o high-level
# replanning, w/o scene-graph memory (`full` is in bench/results/eval_grpo13/loop-llm; `no_replan` makes no
# replanner call). valid_unseen is run in slices of rows, one report each, so the run can span sessions:
#   bash bench/loop_llm_slices.sh FIRST LAST     # rows FIRST..LAST (1-based) of valid_unseen -> out/loop-llm-rest/
#   python bench/merge_reports.py out/loop-llm-rest/merged out/loop-llm-rest/rows-*  # in row order, once all 821 ran
#   python bench/loop_rule_beside.py out/loop-llm-rest/rows-*                        # the rule replanner beside each
# A slice that already has its report is skipped. A slice of 48 rows took 25-33 min alone on 2 AVX2 cores, and 17 min
# once the replanner's batch was sent in groups of similar length (twenty-sixth session; rows 1-48 gave the same
# runs, decisions included). no_replan_high turns off the high-level replanner, which is the LLM one, so it makes no
# model call.
set -euo pipefail
cd "$(dirname "$0")/.."
FIRST=${1:?first row (1-based)}
LAST=${2:?last row}
GT=${GT:-.venv/bin/graphthink}
OUT=${OUT:-out/loop-llm-rest}
VU=data/generated/alfred_valid_unseen.jsonl
export HF_HUB_OFFLINE=1
[ -s $VU ] || $GT dataset alfred --split valid_unseen --out $VU --quiet
ROWS=$(wc -l < $VU)
[[ $FIRST =~ ^[0-9]+$ && $LAST =~ ^[0-9]+$ ]] && (( 1 <= FIRST && FIRST <= LAST && LAST <= ROWS )) || {
  echo "loop_llm_slices: rows must be whole numbers with 1 <= FIRST <= LAST <= $ROWS, not '$FIRST' '$LAST'" >&2; exit 2; }
name=$(printf "rows-%04d-%04d" "$FIRST" "$LAST")
[ -s "$OUT/$name/results.json" ] && { echo "$OUT/$name: done"; exit 0; }
mkdir -p "$OUT/slices"
sed -n "${FIRST},${LAST}p" $VU > "$OUT/slices/$name.jsonl"
$GT eval --planner llm --state-aware --batch-size 48 --threads 2 --quiet --dataset "$OUT/slices/$name.jsonl" \
    --ablation no_replan_low,no_replan_high,no_memory --replanner llm --constrained --report "$OUT/$name"
