#!/usr/bin/env bash
# Rebuild the shipped planner, models/graphthink-alfred-135m (LoRA adapter over the bundled SmolLM2-135M-Instruct),
# with the recipe of its model card:
#   1. training data from the compiler's generators, train scenes only (written under RUNS/data): ALFRED's train
#      split (7 types, 2,400 tasks), 1,200 tasks composed of 2-3 of those types in the types' own phrasing,
#      2,000 composed of 1-3 types with our own paraphrases for half of the parts, and 2,000 more where half the
#      clauses chain two types on one object (put/clean/heat/cool it into a container, then move the container);
#      the long-horizon set stays unseen;
#   2. one SFT stage (configs/sft_planner.yaml: LoRA r=16, lr 1e-3 cosine over 300 steps of 8 rows, bf16 autocast);
#   3. a second SFT stage from that adapter (configs/sft_planner_warm.yaml: lr 5e-4 cosine over 100 steps) on 2,000
#      composed tasks whose chains may be said in one clause and whose treated objects may get two treatments
#      (`dataset composed --fuse 0.5 --double 0.4`), beside 600 fresh train-split and 600 chained rows;
#   4. a third SFT stage from that adapter (the same config, 64 steps) on the 1,147 of 3,000 composed tasks that
#      slice something, the slicing said in words (`dataset composed --slice 0.7 --cut-first 0.6`: "Cut a potato
#      into slices, heat one of them ..."; at most 16 subtasks, scripts/select_rows.py), beside 400 rows of stage
#      2's fused kind and 300 train-split rows;
#   5. GRPO with the task-graph rewards from the third stage's adapter (GRPO_STEPS=20, configs/grpo_planner.yaml:
#      R_inst mode `goal`, advantages not scaled by the group's std, lr 5e-5) on the 81 two-slice composed tasks
#      (at most 13 subtasks) that adapter plans wrong (scripts/grpo_hard_pool.py: a prompt the planner already
#      solves gives GRPO no gradient): 55 that slice each object in its own knife session, 26 that cut both in one;
#      GRPO_STEPS=0 stops at stage 3 (the "w/o GRPO" ablation);
#   6. the adapter, its curves and training facts copied into models/graphthink-alfred-135m/.
# Stages 1 and 2 were trained on data whose slicing always used the plan search's first knife (ButterKnife in
# every train kitchen): their datasets say `--tools first` to regenerate it byte-identical. Stage 3's data and
# GRPO's draw each row's knife among the scene's (`--tools drawn`, the default), so the planner slices with Knife
# where it is the only knife.
# About 70 + 30 + 20 min on an AMX CPU with 2 cores, about 2 h + 45 + 30 min on 2 AVX2 cores, then about 1.5 h
# for GRPO (candidates, the failure pool and 20 steps of 45-90 s).
# Usage: bash scripts/train_planner.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-runs/planner}
GT=${GT:-.venv/bin/graphthink}
PY=${PY:-.venv/bin/python}
GRPO_STEPS=${GRPO_STEPS:-20}
export HF_HUB_OFFLINE=1
D=$RUNS/data
mkdir -p "$D"
[ -s $D/alfred_train.jsonl ] || $GT dataset alfred --split train --n 2400 --tools first --out $D/alfred_train.jsonl --quiet
[ -s $D/alfred_composed.jsonl ] || $GT dataset composed --n 1200 --parts 2,3 --paraphrase 0 --tools first \
    --out $D/alfred_composed.jsonl --quiet
[ -s $D/alfred_composed_v2.jsonl ] || $GT dataset composed --n 2000 --seed 1 --tools first --out $D/alfred_composed_v2.jsonl --quiet
[ -s $D/alfred_composed_chain.jsonl ] || $GT dataset composed --n 2000 --seed 2 --chain 0.5 --tools first \
    --out $D/alfred_composed_chain.jsonl --quiet
[ -d "$RUNS/sft/adapter" ] || $GT train --config configs/sft_planner.yaml --max-steps 300 \
    --dataset $D/alfred_train.jsonl --dataset $D/alfred_composed.jsonl --dataset $D/alfred_composed_v2.jsonl \
    --dataset $D/alfred_composed_chain.jsonl --output "$RUNS/sft"
[ -s $D/alfred_composed_fused.jsonl ] || $GT dataset composed --n 2000 --seed 3 --chain 0.6 --fuse 0.5 --double 0.4 \
    --parts 2,3,2,3,1 --tools first --out $D/alfred_composed_fused.jsonl --quiet
[ -s $D/alfred_train_replay.jsonl ] || $GT dataset alfred --split train --n 600 --seed 1 --tools first \
    --out $D/alfred_train_replay.jsonl --quiet
[ -s $D/alfred_composed_chain_replay.jsonl ] || $GT dataset composed --n 600 --seed 4 --chain 0.5 --tools first \
    --out $D/alfred_composed_chain_replay.jsonl --quiet
[ -d "$RUNS/sft-warm/adapter" ] || $GT train --config configs/sft_planner_warm.yaml --max-steps 100 \
    --init-adapter "$RUNS/sft/adapter" --dataset $D/alfred_composed_fused.jsonl \
    --dataset $D/alfred_train_replay.jsonl --dataset $D/alfred_composed_chain_replay.jsonl --output "$RUNS/sft-warm"
[ -s $D/alfred_composed_slice_all.jsonl ] || $GT dataset composed --n 3000 --seed 21 --chain 0.6 --fuse 0.5 \
    --double 0.4 --slice 0.7 --cut-first 0.6 --parts 2,3,2,3,1 --out $D/alfred_composed_slice_all.jsonl --quiet
[ -s $D/alfred_composed_slice.jsonl ] || $PY scripts/select_rows.py $D/alfred_composed_slice_all.jsonl \
    $D/alfred_composed_slice.jsonl --with-subtask SliceObject --max-horizon 16
[ -s $D/stage3_fused.jsonl ] || $GT dataset composed --n 2000 --seed 3 --chain 0.6 --fuse 0.5 --double 0.4 \
    --parts 2,3,2,3,1 --out $D/stage3_fused.jsonl --quiet
[ -s $D/stage3_train.jsonl ] || $GT dataset alfred --split train --n 600 --seed 1 --out $D/stage3_train.jsonl --quiet
[ -s $D/replay_fused.jsonl ] || { head -n 400 $D/stage3_fused.jsonl > $D/replay_fused.jsonl.part \
    && mv $D/replay_fused.jsonl.part $D/replay_fused.jsonl; }
[ -s $D/replay_train.jsonl ] || { head -n 300 $D/stage3_train.jsonl > $D/replay_train.jsonl.part \
    && mv $D/replay_train.jsonl.part $D/replay_train.jsonl; }
[ -d "$RUNS/sft3/adapter" ] || $GT train --config configs/sft_planner_warm.yaml --max-steps 64 \
    --init-adapter "$RUNS/sft-warm/adapter" --dataset $D/alfred_composed_slice.jsonl \
    --dataset $D/replay_fused.jsonl --dataset $D/replay_train.jsonl --output "$RUNS/sft3"
FINAL="$RUNS/sft3"
if [ "$GRPO_STEPS" -gt 0 ]; then
  # GRPO candidates: two-clause composed tasks (train scenes) that slice two objects within 13 subtasks, in one
  # knife session (seeds 41-43, `--cut-first 0.6`) or in two (seeds 51-60, `--cut-first 0`)
  for s in 41 42 43; do
    [ -s $D/grpo_slice_$s.jsonl ] || $GT dataset composed --n 1500 --seed $s --chain 0.6 --fuse 0.5 --double 0.4 \
        --slice 0.7 --cut-first 0.6 --parts 2 --out $D/grpo_slice_$s.jsonl --quiet
  done
  for s in $(seq 51 60); do
    [ -s $D/grpo_slice_$s.jsonl ] || $GT dataset composed --n 1500 --seed $s --chain 0.6 --fuse 0.5 --double 0.4 \
        --slice 0.3 --cut-first 0 --parts 2 --out $D/grpo_slice_$s.jsonl --quiet
  done
  SELECT="$PY scripts/select_rows.py"
  POOL="$PY scripts/grpo_hard_pool.py --model $RUNS/sft3/adapter --max-horizon 13"
  # one session: seed 41's two-slice rows and its first 120 one-slice rows that say the slicing, then seeds 42-43's
  # other two-slice rows; the pool keeps every other failure that slices two objects after one knife pickup
  [ -s $D/grpo_one_a.jsonl ] || $SELECT $D/grpo_slice_41.jsonl $D/grpo_one_a.jsonl --min-uses SliceObject=2 \
      --max-horizon 13
  [ -s $D/grpo_one_b.jsonl ] || $SELECT $D/grpo_slice_41.jsonl $D/grpo_one_b.jsonl --min-uses SliceObject=1 \
      --max-uses SliceObject=1 --max-horizon 13 --instruction-contains slic --head 120
  [ -s $D/grpo_one_c1.jsonl ] || { cat $D/grpo_one_a.jsonl $D/grpo_one_b.jsonl > $D/grpo_one_c1.jsonl.part \
      && mv $D/grpo_one_c1.jsonl.part $D/grpo_one_c1.jsonl; }
  [ -s $D/grpo_one_c2.jsonl ] || $SELECT $D/grpo_slice_42.jsonl $D/grpo_slice_43.jsonl $D/grpo_one_c2.jsonl \
      --min-uses SliceObject=2 --max-horizon 13 --exclude $D/grpo_one_c1.jsonl
  [ -s $D/grpo_one_f1.jsonl ] || $POOL $D/grpo_one_c1.jsonl $D/grpo_one_f1.jsonl
  [ -s $D/grpo_one_f2.jsonl ] || $POOL $D/grpo_one_c2.jsonl $D/grpo_one_f2.jsonl
  [ -s $D/grpo_one.jsonl ] || $SELECT $D/grpo_one_f1.jsonl $D/grpo_one_f2.jsonl $D/grpo_one.jsonl \
      --min-uses SliceObject=2 --min-uses 'PickupObject(*Knife*)=1' --max-uses 'PickupObject(*Knife*)=1' --every 2
  # two sessions: every failure among seeds 51-60's two-slice rows
  [ -s $D/grpo_two_c.jsonl ] || $SELECT $(for s in $(seq 51 60); do echo $D/grpo_slice_$s.jsonl; done) \
      $D/grpo_two_c.jsonl --min-uses SliceObject=2 --max-horizon 13
  [ -s $D/grpo_two.jsonl ] || $POOL $D/grpo_two_c.jsonl $D/grpo_two.jsonl
  [ -s $D/grpo_pool.jsonl ] || { cat $D/grpo_two.jsonl $D/grpo_one.jsonl > $D/grpo_pool.jsonl.part \
      && mv $D/grpo_pool.jsonl.part $D/grpo_pool.jsonl; }
  [ -d "$RUNS/grpo/adapter" ] || $GT train --config configs/grpo_planner.yaml --max-steps "$GRPO_STEPS" \
      --init-adapter "$RUNS/sft3/adapter" --dataset $D/grpo_pool.jsonl --output "$RUNS/grpo"
  FINAL="$RUNS/grpo"
fi
DEST=models/graphthink-alfred-135m
mkdir -p "$DEST"
cp "$FINAL"/adapter/adapter_config.json "$FINAL"/adapter/adapter_model.safetensors "$FINAL"/adapter/graphthink.json "$DEST"/
cp "$RUNS"/sft/loss_curve.png "$DEST"/sft_loss_curve.png
cp "$RUNS"/sft-warm/loss_curve.png "$DEST"/sft_warm_loss_curve.png
cp "$RUNS"/sft3/loss_curve.png "$DEST"/sft3_loss_curve.png
[ ! -f "$RUNS"/grpo/reward_curve.png ] || cp "$RUNS"/grpo/reward_curve.png "$DEST"/grpo_reward_curve.png
echo "planner written to $DEST ($(du -h "$DEST"/adapter_model.safetensors | cut -f1) adapter)"
