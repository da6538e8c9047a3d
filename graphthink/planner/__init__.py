"""The high-level planner (paper 3.1): backends, prompting strategies, verification, constrained decoding."""

from graphthink.planner.backends import (
    Backend,
    BackendError,
    OpenAIBackend,
    ScriptedBackend,
    TransformersBackend,
    is_local,
    make_backend,
)
from graphthink.planner.core import Attempt, Planner, PlanResult
from graphthink.planner.objects import ObjectsError, load_objects, split_objects
from graphthink.planner.prompting import Example, PromptBuilder, load_examples
from graphthink.planner.rerank import Reranker
from graphthink.planner.verify import PlanError, Verification, verify_completion, verify_steps

__all__ = ["Attempt", "Backend", "BackendError", "Example", "ObjectsError", "OpenAIBackend", "PlanError",
           "PlanResult", "Planner", "PromptBuilder", "Reranker", "ScriptedBackend", "TransformersBackend",
           "Verification", "is_local", "load_examples", "load_objects", "make_backend", "split_objects",
           "verify_completion", "verify_steps"]
