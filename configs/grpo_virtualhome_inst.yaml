# GRPO for the VirtualHome planner, R_inst weighted 4x (issue 14, an experiment). configs/grpo_virtualhome.yaml
# made plans shorter: R_inst was 0 for most groups, so the advantage came from R_node and R_edge, which a shorter
# plan keeps more easily. Here TRL's reward_weights (r_fmt, r_node, r_edge, r_inst) put R_inst at 4x, with R_inst
# mode `goal_share` (the share of the goal's atoms a plan reaches), so a step that reaches more of the goal
# outweighs the validity it may cost. Run: CONFIG=configs/grpo_virtualhome_inst.yaml INST=goal_share
# R=runs/vh-grpo2 bash bench/results/vh_grpo/run.sh
stage: grpo
model: null
dtype: float32
init_adapter: models/graphthink-virtualhome-135m
ablation: null
inst_mode: goal_share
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
  reward_weights: [1.0, 1.0, 1.0, 4.0]
  beta: 0.0
  bf16: false
  gradient_checkpointing: false
  use_cpu: true
  save_steps: 10
  save_total_limit: 1
  dataloader_num_workers: 0
