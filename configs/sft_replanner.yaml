# The LLM replanner (paper 3.3): the shipped planner (--init-adapter) trained further on the rule replanner's
# decisions in closed-loop train-scene episodes (`graphthink dataset replan`: the replanner's prompt -> KEEP or
# REVISE + the new remaining plan), beside replayed planner rows (compact prompt), so that one adapter plans and
# replans. Recipe: bench/results/replan_llm/run.sh.
stage: sft
model: null
init_adapter: models/graphthink-alfred-135m
prompt: compact
seed: 5
torch_threads: 2
sft:
  num_train_epochs: 1
  per_device_train_batch_size: 8
  learning_rate: 5.0e-4
  lr_scheduler_type: cosine
  warmup_steps: 4
  weight_decay: 0.0
  logging_steps: 4
  save_steps: 20
  max_length: 768
