# SFT of the goal guesser (bench/vh_goal_guess.py rows): replanner-kind rows, an instruction -> its goal as conditions.
stage: sft
model: null
lora:
  r: 16
  alpha: 32
  dropout: 0.0
  target_modules: all-linear
prompt: compact      # unused: replanner-kind rows carry their own prompt
seed: 0
torch_threads: 2
sft:                   # passed verbatim to trl.SFTConfig
  num_train_epochs: 3
  per_device_train_batch_size: 8
  gradient_accumulation_steps: 1
  learning_rate: 1.0e-3
  lr_scheduler_type: cosine
  warmup_steps: 10
  weight_decay: 0.0
  logging_steps: 5
  save_steps: 50
  max_length: 320
