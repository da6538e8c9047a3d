# SFT of the shipped planner (models/graphthink-alfred-135m) on this 2-core CPU, one stage: bundled
# SmolLM2-135M-Instruct, compact prompt (scene objects + instruction, ~130 tokens), LoRA r=16 on every linear
# layer, bf16 autocast where the CPU has AMX/AVX512-BF16, lr 1e-3 cosine. Rebuild: scripts/train_planner.sh.
stage: sft
model: null
lora:
  r: 16
  alpha: 32
  dropout: 0.0
  target_modules: all-linear
prompt: compact
seed: 0
torch_threads: 2
sft:                   # passed verbatim to trl.SFTConfig
  num_train_epochs: 1
  per_device_train_batch_size: 8
  gradient_accumulation_steps: 1
  learning_rate: 1.0e-3
  lr_scheduler_type: cosine
  warmup_steps: 10
  weight_decay: 0.0
  logging_steps: 5
  save_steps: 40
  max_length: 384
