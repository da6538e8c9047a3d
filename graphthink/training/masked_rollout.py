"""GRPO's samples drawn under the planner's decoding mask (`sample_under` in the training config).

TRL's own generation samples a plan freely, so most of a group's reward spread comes from R_node and R_edge (a
step on an object the scene lacks, an edge the graph does not have) and a shorter plan wins by making fewer such
mistakes. Under the mask the planner decodes with at inference (`graph`: the plan grammar; `state_aware`: also each
step's preconditions in the type-level state), every sample is graph-valid and executable at type level, so what
still differs within a group is what R_inst scores: whether the plan reaches the task's goal.

`MaskedRollout` is a TRL `rollout_func`: for each prompt of the batch it finds the row the prompt was built from,
builds that row's constraint (its scene, and its initial atoms where the row has them) and samples the completion
with the policy being trained (`TransformersBackend.around`), at the trainer's temperature. The sampling
distribution is the policy's restricted to the mask; the loss scores the tokens under the unmasked policy, as
constrained-decoding RL usually does.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any, Literal

from graphthink.planner.constraint import PlanConstraint
from graphthink.planner.core import Planner
from graphthink.training.data import prompt_text
from gtdomain.ir import Domain

SampleUnder = Literal["none", "graph", "state_aware"]


def _key(prompt: Any) -> str:
    """A prompt as TRL hands it over (chat messages or text) -> the user turn's text."""
    if isinstance(prompt, list):
        return str(prompt[-1]["content"])
    return str(prompt)


class MaskedRollout:
    """rollout_func(prompts, trainer) -> {"prompt_ids", "completion_ids", "logprobs"} with masked samples."""

    def __init__(self, domain: Domain, rows: Sequence[dict[str, Any]], strategy: str, one_shot: bool,
                 mode: SampleUnder, seed: int = 0):
        if mode == "none":
            raise ValueError("MaskedRollout needs a mask: sample_under graph or state_aware")
        self.planner = Planner(domain, backend=None, strategy=strategy, constrained=True,
                               state_aware=mode == "state_aware")
        self.scenes: dict[str, tuple[dict, tuple[tuple[str, ...], ...]]] = {}
        for row in rows:
            initial = row.get("initial") or ()
            if isinstance(initial, str):
                initial = json.loads(initial)
            key = prompt_text(domain, row, strategy, one_shot)
            self.scenes.setdefault(key, (row["env_objects"], tuple(tuple(a) for a in initial)))
        self._constraints: dict[str, PlanConstraint | None] = {}
        self.seed = seed
        self._backend = None

    def constraint(self, prompt: Any) -> PlanConstraint | None:
        """The prompt's row's decoding constraint; None (free sampling) where the scene admits no graph-valid plan
        (no subtask of the domain can take its objects), as the planner would fail on it too."""
        key = _key(prompt)
        if key not in self._constraints:
            if key not in self.scenes:
                raise KeyError("a GRPO prompt that no training row builds: the masked rollout cannot find its scene")
            env, initial = self.scenes[key]
            try:
                self._constraints[key] = self.planner.constraint(env, initial)
            except ValueError:
                self._constraints[key] = None
        return self._constraints[key]

    def __call__(self, prompts: list[Any], trainer: Any) -> dict[str, list]:
        from graphthink.planner.backends import TransformersBackend

        model = trainer.accelerator.unwrap_model(trainer.model_wrapped)
        tok = trainer.processing_class
        if self._backend is None or self._backend.model is not model:
            self._backend = TransformersBackend.around(model, tok, seed=self.seed)
        backend = self._backend
        eos = tok.eos_token_id
        encoded = [backend.encode(p) for p in prompts]
        was_training = model.training
        model.eval()  # no dropout while sampling
        try:
            tokens, ended, _, _ = backend.decode_batch(encoded, trainer.max_completion_length, trainer.temperature,
                                                       [self.constraint(p) for p in prompts])
        finally:
            model.train(was_training)
        completions = [[*t, eos] if end or not t else t for t, end in zip(tokens, ended, strict=True)]
        return {"prompt_ids": encoded, "completion_ids": completions, "logprobs": None}
