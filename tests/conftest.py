"""Shared test set-up: offline hubs, headless plots, one model load per session."""

from __future__ import annotations

import os

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")

import pytest


@pytest.fixture(scope="session")
def bundled_lm():
    """The bundled SmolLM2-135M-Instruct (model, tokenizer), loaded once for the whole test session."""
    import torch

    from graphthink.models import load_causal_lm

    torch.set_num_threads(1)
    return load_causal_lm()


@pytest.fixture(scope="session")
def alfred_domain():
    from graphthink.domain import load_domain

    return load_domain()


@pytest.fixture(scope="session")
def alfred_rows():
    """Rows of the datasets' generator as dicts (as JSONL has them): 42 train rows, 14 valid_unseen rows."""
    from graphthink.datasets.generators import generate, spec_for

    return {split: [r.model_dump() for r in generate(spec_for(split), n, progress=False)]
            for split, n in (("train", 42), ("valid_unseen", 14))}
