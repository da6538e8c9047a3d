# The "with task-graph prompt" row of the planner ablations (issue 12): the shipped planner
# (models/graphthink-alfred-135m, trained on the compact prompt) trained further on the full task-graph prompt
# (subtasks, the graph, the rules, the one-shot example: ~850 tokens a prompt against ~130), so that the same
# weights can be compared under the two prompts. The prompt prefix every row shares runs once per batch
# (graphthink.training.prefix_loss). Recipe: bench/results/taskgraph_prompt/run.sh.
stage: sft
model: null
init_adapter: models/graphthink-alfred-135m
prompt: task_graph
seed: 3
torch_threads: 2
sft:
  num_train_epochs: 1
  per_device_train_batch_size: 8
  learning_rate: 5.0e-4
  lr_scheduler_type: cosine
  warmup_steps: 5
  weight_decay: 0.0
  logging_steps: 5
  save_steps: 20
  max_length: 1280
