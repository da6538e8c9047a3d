# CI smoke of the planner's training recipe on CPU: GRPO from the shipped adapter (models/graphthink-alfred-135m),
# compact prompt, one step of 4 plans sampled at temperature 1.5 on composed tasks, so that the rewards vary.
stage: grpo
model: null
init_adapter: models/graphthink-alfred-135m
prompt: compact
assistant_prefix: ""
max_rows: 4
seed: 0
torch_threads: 1
grpo:
  max_steps: 1
  per_device_train_batch_size: 4
  num_generations: 4
  max_completion_length: 160   # a two-clause composed plan: up to ~140 tokens
  learning_rate: 1.0e-5
  temperature: 1.5   # the planner is confident on train rows: at 1.0 its 4 plans can all score alike
  beta: 0.0
  bf16: false
  gradient_checkpointing: false
  use_cpu: true
  save_steps: 1
  save_total_limit: 1
  dataloader_num_workers: 0
