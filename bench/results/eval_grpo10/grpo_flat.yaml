# Eleventh-session GRPO experiment (bench/results/eval_grpo10/pool.sh), third run: R_inst mode `goal`, advantages
# not scaled by the group's std (a group whose plans differ by a sliver of R_node no longer gets unit
# advantages), half the learning rate; checkpoints kept for the 20-step chunks.
stage: grpo
model: null
dtype: float32
init_adapter: runs/planner/sft-warm/adapter   # scripts/train_planner.sh passes --init-adapter
ablation: null
inst_mode: goal
prompt: compact
assistant_prefix: ""   # the fine-tuned model writes the contract itself
seed: 0
torch_threads: 2
grpo:
  max_steps: 60
  per_device_train_batch_size: 8
  gradient_accumulation_steps: 1
  num_generations: 4           # two prompts, 4 sampled plans each per step: the groups whose advantages GRPO uses
  max_completion_length: 224   # a 16-subtask plan is ~200 tokens
  learning_rate: 5.0e-5       # half of configs/grpo_planner.yaml's
  lr_scheduler_type: constant
  temperature: 1.0
  scale_rewards: none         # advantages are reward differences, not divided by the group's std
  beta: 0.0
  bf16: false
  gradient_checkpointing: false
  use_cpu: true
  save_steps: 10
  save_total_limit: 2
  dataloader_num_workers: 0
