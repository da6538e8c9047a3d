# Teach a trained planner a new skill (examples/new_skill: Dress; bench/results/novel_skills: ALFRED with
# --init-adapter models/graphthink-alfred-135m): continues
# models/graphthink-virtualhome-135m (init_adapter) on the skill's rows (`graphthink dataset skill`) mixed with a
# quarter of its own train rows (replay, so the old tasks are not forgotten). As sft_virtualhome_cpu.yaml, with a
# lower learning rate for a warm start. Recipe: examples/new_skill/train.sh.
stage: sft
model: null
init_adapter: models/graphthink-virtualhome-135m
prompt: compact
seed: 0
torch_threads: 2
sft:                   # passed verbatim to trl.SFTConfig
  num_train_epochs: 1
  per_device_train_batch_size: 8
  gradient_accumulation_steps: 1
  learning_rate: 5.0e-4
  lr_scheduler_type: cosine
  warmup_steps: 2
  weight_decay: 0.0
  logging_steps: 2
  save_steps: 50
  max_length: 512
