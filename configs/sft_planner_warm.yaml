# Second SFT stage of the shipped planner: the first stage's adapter (--init-adapter) trained further on composed
# tasks with one-clause chains and doubly treated objects (`dataset composed --fuse --double`), beside replayed
# train-split and chained rows; see scripts/train_planner.sh.
stage: sft
model: null
lora:
  r: 16
  alpha: 32
  dropout: 0.0
  target_modules: all-linear
prompt: compact
seed: 1
torch_threads: 2
sft:
  num_train_epochs: 1
  per_device_train_batch_size: 8
  learning_rate: 5.0e-4
  lr_scheduler_type: cosine
  warmup_steps: 5
  weight_decay: 0.0
  logging_steps: 5
  save_steps: 30
  max_length: 384
