# Qwen2.5-7B-Instruct on GPU(s): TRL GRPOTrainer with vLLM generation (see docs/training.md).
# Single GPU:  graphthink train --dataset DATA --config configs/gpu_qwen7b.yaml --output runs/qwen7b
# Multi-GPU:   accelerate launch --config_file configs/accelerate_multi_gpu.yaml -m graphthink.cli train ...
model: /models/Qwen2.5-7B-Instruct   # a local HF directory (nothing is downloaded)
dtype: bfloat16
lora: {r: 64, alpha: 128, dropout: 0.05, target_modules: all-linear}
ablation: null
one_shot: true
seed: 0
torch_threads: null
grpo:
  num_train_epochs: 1
  per_device_train_batch_size: 8      # completions per device per step
  gradient_accumulation_steps: 4      # generation batch 32 per device = 4 prompts x 8 generations
  num_generations: 8
  max_completion_length: 512
  learning_rate: 1.0e-5
  lr_scheduler_type: cosine
  warmup_steps: 10
  temperature: 1.0
  beta: 0.0
  loss_type: dapo
  bf16: true
  gradient_checkpointing: true
  use_vllm: true                      # TRL's vLLM generation; false falls back to transformers.generate
  vllm_mode: colocate                 # vLLM shares the training GPUs; "server" uses `trl vllm-serve`
  vllm_gpu_memory_utilization: 0.35
  vllm_tensor_parallel_size: 1
  save_steps: 50
  save_total_limit: 3
  logging_steps: 1
  log_completions: true
