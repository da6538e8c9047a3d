# Eleventh-session GRPO experiment (bench/results/eval_grpo10/pool.sh): configs/grpo_planner.yaml with R_inst
# mode `goal` (a plan that reaches the row's goal scores as the GT plan does), checkpoints kept for the 20-step
# chunks.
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
  learning_rate: 1.0e-4       # LoRA; 3e-5 over 20 steps moved nothing (model card)
  lr_scheduler_type: constant
  temperature: 1.0
  beta: 0.0
  bf16: false
  gradient_checkpointing: false
  use_cpu: true
  save_steps: 10
  save_total_limit: 2
  dataloader_num_workers: 0
