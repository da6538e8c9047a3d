# The 30-step CPU GRPO run of bench/results/grpo.md: bundled SmolLM2-135M-Instruct, task-graph prompt,
# LoRA on the top 8 of 30 decoder layers (the backward pass stays out of the lower 22: CPU time per step).
model: null
dtype: float32
lora:
  r: 16
  alpha: 32
  dropout: 0.0
  target_modules: [q_proj, k_proj, v_proj, o_proj, gate_proj, up_proj, down_proj]
  layers: [22, 23, 24, 25, 26, 27, 28, 29]
ablation: null
one_shot: true
assistant_prefix: "<think>"   # prefilled: the bundled model starts "<think>" with p = 0.1% (see docs)
seed: 0
torch_threads: 1
grpo:
  max_steps: 30
  per_device_train_batch_size: 4
  gradient_accumulation_steps: 1
  num_generations: 4
  max_completion_length: 64
  learning_rate: 1.0e-4
  lr_scheduler_type: constant
  temperature: 0.7
  beta: 0.0
  bf16: false
  gradient_checkpointing: false
  use_cpu: true
  save_steps: 1
  save_total_limit: 3
  log_completions: true
  num_completions_to_print: 1
  dataloader_num_workers: 0
