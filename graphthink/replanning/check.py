"""Check a revised remaining plan with the planner's verifier (graphthink.planner.verify).

The executed prefix and the revision are verified as one plan from the initial state: node level (objects of
the right meta-classes in the scene), edge level (every transition, including the one from the last executed
step into the revision, is an edge of the task graph) and state level (preconditions hold when each step
runs). Only problems inside the revision count: the prefix has already run.
"""

from __future__ import annotations

from collections.abc import Sequence

from graphthink.plan import Step
from graphthink.planner.verify import verify_steps
from graphthink.semantics import EnvObjects
from gtdomain.ir import Domain


def check_revision(domain: Domain, env_objects: EnvObjects, done: Sequence[Step],
                   revision: Sequence[Step]) -> list[str]:
    """Feedback lines for the problems of `revision` run after `done` (empty: a valid continuation)."""
    if not revision:
        return []
    result = verify_steps(domain, (*done, *revision), env_objects)
    offset = len(done)
    return [f"Step {e.step - offset}: {e.message}" + (f" Fix: {e.fix}" if e.fix else "")
            for e in result.errors if e.step > offset]
