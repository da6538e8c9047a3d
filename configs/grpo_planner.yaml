# GRPO stage of the shipped planner (models/graphthink-alfred-135m): continues the third SFT stage's adapter
# (init_adapter) with the task-graph rewards R_fmt + R_node + R_edge + R_inst, compact prompt, on this 2-core CPU,
# over a pool of train-side composed tasks the SFT planner fails (scripts/grpo_hard_pool.py).
# Two settings go beyond the paper, chosen by the eleventh session's dev check (BENCHMARKS.md, "GRPO with a balanced
# pool"): R_inst mode `goal` (a plan that reaches the row's goal in the domain semantics scores 1.0, like the GT
# plan: the generated GT plan's choice of knife or put-down place is arbitrary) and advantages not divided by the
# group's std (`scale_rewards: none`: a group whose plans differ by a sliver of R_node gets a sliver of advantage).
# The paper's two-stage R_inst and std-scaled advantages: bench/results/eval_grpo10/grpo.yaml.
# Rebuild everything: scripts/train_planner.sh (docs/training.md).
stage: grpo
model: null
dtype: float32
init_adapter: runs/planner/sft3/adapter   # scripts/train_planner.sh passes --init-adapter
ablation: null
inst_mode: goal
prompt: compact
assistant_prefix: ""   # the fine-tuned model writes the contract itself
seed: 0
torch_threads: 2
grpo:
  max_steps: 20
  per_device_train_batch_size: 8
  gradient_accumulation_steps: 1
  num_generations: 4           # two prompts, 4 sampled plans each per step: the groups whose advantages GRPO uses
  max_completion_length: 224   # a 16-subtask plan is ~200 tokens
  learning_rate: 5.0e-5       # LoRA, constant; 1e-4 with std-scaled advantages unlearnt solved rows (dev check)
  lr_scheduler_type: constant
  temperature: 1.0
  scale_rewards: none         # advantages are reward differences, not divided by the group's std
  beta: 0.0
  bf16: false
  gradient_checkpointing: false
  use_cpu: true
  save_steps: 10
  save_total_limit: 1
  dataloader_num_workers: 0
