#!/usr/bin/env bash
# The VirtualHome baseline rows of BENCHMARKS ("the planner's input from the scene, the 105 test tasks") rerun with
# the planner, grounding and judge as they are now, so that every row beside the shipped planner is judged the same
# way: the untrained base (task-graph prompt), the rag baseline (base, BM25 k=2 from the train split) and the
# ALFRED planner cross-domain on domains/alfred_virtualhome.gt without VirtualHome data. One report each under
# out/vh-baselines/ (a report that exists is skipped):
#   bash bench/vh_baselines.sh
# The few-shot row is not rerun: 91 % of its plans do not parse, which no grounding changes.
set -euo pipefail
cd "$(dirname "$0")/.."
(( $# == 0 )) || { echo "vh_baselines: takes no arguments, not '$*' (OUT=DIR sets where the reports go)" >&2; exit 2; }
GT=${GT:-.venv/bin/graphthink}
OUT=${OUT:-out/vh-baselines}
export HF_HUB_OFFLINE=1
run() {  # NAME ARGS...: one report
  local name=$1; shift
  [ -s "$OUT/$name/results.json" ] && { echo "$OUT/$name: done"; return 0; }
  echo "$(date -u +%T) $name"
  $GT eval --env virtualhome --planner llm --quiet --report "$OUT/$name" "$@"
}
mkdir -p "$OUT"
run base --model base --constrained
run rag --model base --strategy rag --constrained
run cross_domain --model planner --domain domains/alfred_virtualhome.gt --state-aware
