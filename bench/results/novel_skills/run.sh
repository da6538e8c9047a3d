#!/usr/bin/env bash
# The shipped ALFRED planner taught alfred_novel.gt's new skills (break, fill, empty, throw, dirty, cook, use up,
# drop, push) from compiler-generated rows: `graphthink dataset skill` on ALFRED's train scenes (placements
# apart from the novel set's), mixed with ALFRED replay rows (train split + composed), then 100 SFT steps from
# models/graphthink-alfred-135m with the new-skill config. Evaluated on the full novel set (all 120 floor plans),
# its rows in valid_unseen's scenes, and valid_unseen (what the planner knew before). About 30 min on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../../.."
GT=${GT:-.venv/bin/graphthink}
PY=${PY:-.venv/bin/python}
R=${R:-runs/novel-skills}
export HF_HUB_OFFLINE=1
mkdir -p $R/data
[ -s $R/data/skills.jsonl ] || $GT dataset skill --domain domains/alfred_novel.gt --n 400 --out $R/data/skills.jsonl --quiet
[ -s $R/data/train.jsonl ] || $GT dataset alfred --split train --n 240 --seed 7 --out $R/data/train.jsonl --quiet
[ -s $R/data/composed.jsonl ] || $GT dataset composed --n 160 --seed 8 --chain 0.5 --out $R/data/composed.jsonl --quiet
[ -d $R/sft/adapter ] || $GT train --stage sft --domain domains/alfred_novel.gt --config configs/sft_new_skill.yaml \
    --init-adapter models/graphthink-alfred-135m --dataset $R/data/skills.jsonl --dataset $R/data/train.jsonl \
    --dataset $R/data/composed.jsonl --max-steps 100 --output $R/sft
[ -s data/generated/novel.jsonl ] || $GT dataset novel --out data/generated/novel.jsonl --quiet
[ -s data/generated/alfred_valid_unseen.jsonl ] || $GT dataset alfred --split valid_unseen \
    --out data/generated/alfred_valid_unseen.jsonl --quiet
E="$GT eval --planner llm --model $R/sft/adapter --state-aware --batch-size 48 --threads 2 --quiet"
OUT=${OUT:-out/novel-skills}
[ -s $OUT/novel/results.json ] || $E --dataset data/generated/novel.jsonl --report $OUT/novel
[ -s $OUT/VU/results.json ] || $E --dataset data/generated/alfred_valid_unseen.jsonl --report $OUT/VU
