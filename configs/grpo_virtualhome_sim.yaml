# GRPO for the VirtualHome planner: samples under the state-aware mask (as configs/grpo_virtualhome_masked.yaml)
# and r_sim beside the task-graph rewards: 1 when the VirtualHome simulator says the plan reaches the row's task
# goal (training/sim_reward.py), the judgement the 105 test tasks get (issue 14, an experiment).
# Run: CONFIG=configs/grpo_virtualhome_sim.yaml INST=goal_share R=runs/vh-grpo2 bash bench/results/vh_grpo/run.sh
stage: grpo
model: null
dtype: float32
init_adapter: models/graphthink-virtualhome-135m
ablation: null
inst_mode: goal_share
prompt: compact
assistant_prefix: ""
sample_under: state_aware
simulator_reward: true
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
