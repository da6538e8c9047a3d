"""Training rows for the LLM replanner, taken from the rule replanner's decisions in closed-loop episodes.

The trained planner was never shown the replanner's prompt, so as the LLM replanner it answered KEEP at every
call and the rules made every revision. This module runs dataset rows (train scenes) through the closed loop with
the rule replanner and keeps each decision of an episode that reached its goal as one row: the prompt the model
would have read at that trigger (`Decision.prompt`, the replanner's own `replan_prompt`) and the answer the rules
gave, in the replanner's contract (`KEEP`, or `REVISE ` + the plan contract of the new remaining plan). Budget
decisions and give-ups are not kept. Checkpoint KEEPs outnumber revisions about 3 to 1; `keep_per_revise` caps
them (drawn with the seed) so that the rows teach both verdicts.
"""

from __future__ import annotations

import random
from collections import Counter
from collections.abc import Iterable, Iterator, Sequence

from pydantic import BaseModel, ConfigDict
from tqdm import tqdm

from graphthink.datasets.rows import Row
from graphthink.envs.alfred import PerceptionNoise
from graphthink.plan import format_answer
from graphthink.replanning.decision import Decision
from gtdomain.ir import Domain

KIND = "replan"


class ReplanRow(BaseModel):
    """One replanner decision to learn: `prompt` (the replanner prompt) -> `answer` (its verdict text)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    id: str
    kind: str = KIND
    domain: str
    task: str  # the dataset row whose episode gave this decision
    trigger: str  # low_level_error | subtask_done
    prompt: str
    answer: str


def answer_text(decision: Decision) -> str:
    """The replanner contract's text for a decision: `KEEP`, or `REVISE <think></think><answer>...</answer>`
    (empty think, as the constrained revision grammar writes it)."""
    return "KEEP" if decision.verdict == "keep" else "REVISE " + format_answer(decision.plan)


def _learnable(decisions: Sequence[Decision]) -> list[Decision]:
    return [d for d in decisions if d.source == "rule" and d.verdict in ("keep", "revise")]


def replan_rows(domain: Domain, rows: Iterable[Row], noise: tuple[float, float] | None = None,
                keep_per_revise: float = 1.0, seed: int = 0, progress: bool = False,
                stats: Counter[str] | None = None) -> Iterator[ReplanRow]:
    """The learnable decisions of each row's closed-loop episode (full loop, rule replanner, the row's GT plan;
    with `noise` (miss, wrong) the world's perception noise seeded by the row). `stats` counts episodes run,
    episodes that failed (their decisions are dropped) and the rows written by verdict."""
    from graphthink.loop import ablation, run_episode
    from graphthink.memory.vocab import Vocabulary
    from graphthink.replanning.episodes import from_row
    from graphthink.replanning.replanner import Replanner

    rng = random.Random(seed)
    vocab = Vocabulary(domain)
    counts = stats if stats is not None else Counter()
    rows = list(rows)
    for row in tqdm(rows, desc="dataset replan", unit="episode", disable=not progress):
        replanner = Replanner(domain)
        world_noise = PerceptionNoise(noise[0], noise[1], row.seed) if noise else None
        trace = run_episode(domain, vocab, from_row(row, world_noise), replanner, ablation("full"))
        counts["episodes"] += 1
        if not trace.success:
            counts["failed episodes"] += 1
            continue
        decisions = _learnable(replanner.log)
        revisions = sum(d.verdict == "revise" for d in decisions)
        keeps = [i for i, d in enumerate(decisions) if d.verdict == "keep"]
        kept = set(rng.sample(keeps, min(len(keeps), round(keep_per_revise * max(revisions, 1)))))
        for i, d in enumerate(decisions):
            if d.verdict == "keep" and i not in kept:
                continue
            counts[d.verdict] += 1
            yield ReplanRow(id=f"{row.id}#{i}", domain=row.domain, task=row.id, trigger=d.trigger.kind,
                            prompt=d.prompt, answer=answer_text(d))
