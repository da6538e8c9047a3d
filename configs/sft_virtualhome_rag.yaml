# The VirtualHome planner on the retrieving prompt (compact_rag): the shipped VirtualHome adapter trained further
# with each row shown its 3 most similar train rows of other programs (BM25 over the instructions), so it learns to
# read solved tasks of the same family. The rows it retrieves from ship with the adapter (retrieval.jsonl).
stage: sft
model: null
init_adapter: models/graphthink-virtualhome-135m
prompt: compact_rag
examples_k: 3
seed: 0
torch_threads: 2
sft:                   # passed verbatim to trl.SFTConfig
  num_train_epochs: 1
  per_device_train_batch_size: 8
  gradient_accumulation_steps: 1
  learning_rate: 5.0e-4
  lr_scheduler_type: cosine
  warmup_steps: 5
  weight_decay: 0.0
  logging_steps: 2
  save_steps: 10
  max_length: 1280
