"""The GRPO pool keeps exactly the rows whose plan misses the goal."""

from __future__ import annotations

from graphthink.datasets.rows import Row
from graphthink.eval.planners import OraclePlanner, PlanResult
from graphthink.training.hard_pool import failed_rows


class DropLastStepOfOddRows:
    """Plans a row's GT plan without its last step when the row's index is odd (the goal is then unmet)."""

    name = "drop-last"

    def plan_task(self, row: Row) -> PlanResult:
        steps = row.plan_steps()
        return PlanResult(steps[:-1] if int(row.id.rsplit("-", 1)[-1]) % 2 else steps)


def test_failed_rows_are_the_rows_whose_plan_misses_the_goal(alfred_domain, alfred_rows):
    rows = [Row.model_validate({**r, "id": f"t-{i}"}) for i, r in enumerate(alfred_rows["train"][:10])]
    assert list(failed_rows(alfred_domain, rows, OraclePlanner(), batch_size=4, progress=False)) == []
    hard = list(failed_rows(alfred_domain, rows, DropLastStepOfOddRows(), batch_size=4, progress=False))
    assert [r.id for r in hard] == [f"t-{i}" for i in range(1, 10, 2)]
