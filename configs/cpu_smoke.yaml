# CPU smoke run: a few GRPO steps with the bundled SmolLM2-135M-Instruct (CI-sized; see docs/training.md).
model: null            # the bundled model (graphthink.models); or a local HF directory
dtype: float32
lora:                  # LoRA on the top 4 of 30 decoder layers keeps the CPU backward pass short
  r: 8
  alpha: 16
  dropout: 0.0
  target_modules: [q_proj, k_proj, v_proj, o_proj, gate_proj, up_proj, down_proj]  # a list when `layers` is set
  layers: [26, 27, 28, 29]
ablation: null         # full GRPO; or a row of tab:ablation_grpo, e.g. no_edge
one_shot: true         # the domain's one-shot example keeps the format reward varying
assistant_prefix: "<think>"   # prefilled answer start: the bundled model rarely begins the contract itself
max_rows: 8
seed: 0
torch_threads: 1
grpo:                  # passed verbatim to trl.GRPOConfig
  max_steps: 2
  per_device_train_batch_size: 4
  gradient_accumulation_steps: 1
  num_generations: 4   # generation batch (4 x 1) is divisible by num_generations
  max_completion_length: 32
  learning_rate: 1.0e-5
  temperature: 1.0
  beta: 0.0
  bf16: false
  gradient_checkpointing: false
  use_cpu: true
  save_steps: 1
  save_total_limit: 2
  dataloader_num_workers: 0
