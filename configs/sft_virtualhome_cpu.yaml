# SFT of the VirtualHome planner (graphthink dataset virtualhome --split train): as sft_cpu.yaml, but room for the
# longer VirtualHome rows (compact prompt ~290 tokens: the whole scene; plans up to ~150 tokens): max_length 512.
stage: sft
model: null
lora:
  r: 16
  alpha: 32
  dropout: 0.0
  target_modules: all-linear
prompt: compact
rerank_k: 5            # the planner weighs its plan against the 5 most similar training tasks' (retrieval.jsonl)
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
  save_steps: 50
  max_length: 512
