# GRPO for the VirtualHome planner with its samples drawn under the state-aware mask (issue 14, an experiment).
# Free sampling (configs/grpo_virtualhome.yaml, _inst.yaml) made plans shorter: a sampled step on a wrong object
# or off the graph costs R_node / R_edge, so the shorter plan of a group won. Under the mask the planner decodes
# with at inference (training/masked_rollout.py) every sample is graph-valid and type-level executable, R_node and
# R_edge are 1 for all of them, and the advantage is R_inst's: the share of the goal a plan reaches (goal_share).
# Run: CONFIG=configs/grpo_virtualhome_masked.yaml INST=goal_share R=runs/vh-grpo2 bash bench/results/vh_grpo/run.sh
stage: grpo
model: null
dtype: float32
init_adapter: models/graphthink-virtualhome-135m
ablation: null
inst_mode: goal_share
prompt: compact
assistant_prefix: ""
sample_under: state_aware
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
