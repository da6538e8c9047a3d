# GRPO for the VirtualHome planner (issue 14, an experiment: the shipped VirtualHome adapter is SFT only): continues
# models/graphthink-virtualhome-135m with the rewards compiled from domains/virtualhome.gt (R_fmt + R_node +
# R_edge + R_inst), compact prompt, on the train-split rows that adapter plans wrong at type level
# (scripts/grpo_hard_pool.py). As configs/grpo_planner.yaml (R_inst mode `goal`: a plan reaching the row's goal
# in the domain semantics scores like the GT program; advantages not divided by the group's std), with room for
# VirtualHome's longer answers. Recipe: bench/results/vh_grpo/run.sh.
stage: grpo
model: null
dtype: float32
init_adapter: models/graphthink-virtualhome-135m
ablation: null
inst_mode: goal
prompt: compact
assistant_prefix: ""
seed: 0
torch_threads: 2
grpo:
  max_steps: 20
  per_device_train_batch_size: 8
  gradient_accumulation_steps: 1
  num_generations: 4
  max_completion_length: 192   # VirtualHome plans run to ~150 tokens
  learning_rate: 5.0e-5
  lr_scheduler_type: constant
  temperature: 1.0
  scale_rewards: none
  beta: 0.0
  bf16: false
  gradient_checkpointing: false
  use_cpu: true
  save_steps: 10
  save_total_limit: 1
  dataloader_num_workers: 0
