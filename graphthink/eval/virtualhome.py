"""`graphthink eval --env virtualhome`: plans for the VirtualHome test split (the oracle's GT plans or the LLM
planner's), judged by the one judge (graphthink.eval.judge; execution in the evolving-graph simulator)."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from tqdm import tqdm

from graphthink.datasets.virtualhome import VHTask
from graphthink.envs.virtualhome.evaluate import planner_view
from graphthink.envs.virtualhome.transfer import to_cross_domain
from graphthink.eval.judge import Judgement, judge
from graphthink.eval.report import write_virtualhome_report
from graphthink.plan import Step
from gtdomain.ir import Domain

# task -> (steps, "" or "category: message" when no plan could be made, e.g. "parsing: ...", "unsupported: ...")
PlanFn = Callable[[VHTask], tuple[list[Step], str]]

VH_PLANNERS = ("oracle", "llm")
DEFAULT_DOMAIN = "domains/virtualhome.gt"


def evaluate(domain: Domain, tasks: Sequence[VHTask], plan_fn: PlanFn, name: str = "plans",
             progress: bool = True) -> list[Judgement]:
    """Plan every task with `plan_fn` and judge the plan (its planning time is the judgement's seconds)."""
    out = []
    for task in tqdm(tasks, desc=f"virtualhome {name}", unit="task", disable=not progress):
        t0 = time.perf_counter()
        steps, err = plan_fn(task)
        out.append(judge(domain, task, steps, time.perf_counter() - t0, error=err))
    return out


def gt_plans(task: VHTask) -> tuple[list[Step], str]:
    return task.plan_steps(), ""


def vh_tasks(n: int | None = None, seed: int = 0, test_fraction: float = 0.3) -> tuple[list[VHTask],
                                                                                         list[VHTask]]:
    """(train, test): the task set's split; `n` subsamples the test split over the families."""
    from graphthink.datasets.virtualhome import load_tasks, split, subsample

    train, test = split(load_tasks(), test_fraction, seed)
    return train, (subsample(test, n, seed) if n else test)


def oracle_plan_fn(domain: Domain) -> PlanFn:
    """The task's GT plan; in a cross-domain layer (domains/alfred_virtualhome.gt) the GT plan rewritten into
    its subtasks (graphthink.envs.virtualhome.transfer, as `python -m graphthink.envs.virtualhome gt`)."""

    def plan_fn(task: VHTask):
        steps = task.plan_steps()
        if all(s.action in domain.subtask_by_name for s in steps):
            return steps, ""
        steps, _ = to_cross_domain(domain, steps)
        return steps, "" if steps else "unsupported: no step of the GT plan has a cross-domain counterpart"

    return plan_fn


def llm_plan_fn(domain: Domain, train: Sequence[VHTask], backend, strategy: str, constrained: bool,
                verify: bool, k: int = 2, state_aware: bool = False, examples: Sequence | None = None,
                rerank: int = 0, **planner_opts: Any) -> PlanFn:
    """The LLM planner as a PlanFn (rag/few_shot/compact_rag examples and the `rerank` most similar solved tasks
    to rerank against: `examples`, else the train split, in `domain`'s names; `planner_opts` such as
    max_iterations, max_new_tokens go to graphthink.planner.Planner)."""
    from graphthink.planner import Planner
    from graphthink.planner.prompting import RETRIEVING, Example
    from graphthink.planner.rerank import Reranker

    if examples is None and (rerank or strategy in (*RETRIEVING, "few_shot")):
        examples = [Example(t.instruction, t.gt_plan, planner_view(domain, t)[0]) for t in train]
    planner = Planner(domain, backend, strategy=strategy, constrained=constrained, verify=verify,
                      examples=examples, k=k, state_aware=state_aware,
                      rerank=Reranker(examples, rerank) if rerank else None, **planner_opts)

    def plan_fn(task: VHTask):
        env, initial = planner_view(domain, task)
        try:
            res = planner.plan(task.instruction, env, extra_state=initial)
        except ValueError as err:  # no subtask of the domain can take the task's objects
            return [], f"unsupported: {err}"
        return res.plan, ("" if res.plan else "parsing: the planner's output has no parsable steps")

    return plan_fn


def run(domain: Domain, names: Sequence[str], out: str | Path, n: int | None, backend_spec: str | None = None,
        model: str | None = None, strategy: str | None = None, constrained: bool = False, verify: bool = True,
        progress: bool = True, state_aware: bool = False, rerank: int | None = None, threads: int = 1
        ) -> dict[str, list]:
    """Evaluate each planner in `names` on the (subsampled) test split and write the report into `out`
    (`rerank`: candidates from that many solved tasks, None: as many as the model's card says, 0: none;
    `threads`: torch threads of a local model)."""
    from graphthink.models import card_count, default_strategy, planner_for, retrieval_rows

    train, tasks = vh_tasks(n)
    results = {}
    backend = None
    # The default is the domain's own shipped adapter (models/graphthink-virtualhome-135m for virtualhome.gt,
    # compact prompt); without one, the base model and the task-graph prompt (the ALFRED planner on
    # alfred_virtualhome.gt, cross-domain transfer, is `--model planner`).
    model = model or planner_for(domain.name) or "base"
    strategy = strategy or default_strategy(model)
    for name in names:
        if name == "oracle":
            fn, label = oracle_plan_fn(domain), "oracle"  # the GT-abstraction ceiling
        else:
            if backend is None:
                from graphthink.planner import make_backend

                backend = make_backend(backend_spec, model, threads=threads)
            # an adapter that ships its training rows retrieves from them (else from the train split)
            shown = card_count(model, "rerank_k", 0) if rerank is None else rerank
            fn = llm_plan_fn(domain, train, backend, strategy, constrained, verify,
                             k=card_count(model, "examples_k", 2), state_aware=state_aware,
                             examples=retrieval_rows(model), rerank=shown)
            label = f"llm {Path(model).name} {strategy}" + (" state-aware" if state_aware else
                                                             " constrained" if constrained else "") + \
                (f" rerank {shown}" if shown else "")
        results[label] = evaluate(domain, tasks, fn, name=label, progress=progress)
    write_virtualhome_report(Path(out), results)
    return results
