"""GRPO training of the planner with the task-graph rewards (paper 3.1.3), on TRL's GRPOTrainer."""
