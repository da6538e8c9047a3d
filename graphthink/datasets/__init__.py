"""Task datasets (JSONL): ALFRED's 7 task types per split, the long-horizon set, the novel-task set.

    from graphthink.datasets import generate, spec_for, read_rows, write_rows
    write_rows("valid_unseen.jsonl", generate(spec_for("valid_unseen"), n=821, seed=0))
"""

from graphthink.datasets.generators import DEFAULT_N, Spec, Stats, generate, spec_for, split_floor_plans
from graphthink.datasets.rows import DatasetError, Row, read_rows, write_rows

__all__ = ["DEFAULT_N", "DatasetError", "Row", "Spec", "Stats", "generate", "read_rows", "spec_for",
           "split_floor_plans", "write_rows"]
