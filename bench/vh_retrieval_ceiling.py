"""What retrieval alone gives on the VirtualHome test split, and the ceiling of reranking (BENCHMARKS.md,
"retrieve and rerank"): the plan of the most similar solved task copied (BM25 over the instructions, no model),
and how often one of the k most similar distinct plans that verify in the scene, or the model's own plan (from a
`graphthink eval --env virtualhome` report), reaches the goal.

    python bench/vh_retrieval_ceiling.py [--k 5] [--report out/vhrerank/k0]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from graphthink.domain import load_domain
from graphthink.envs.virtualhome.evaluate import planner_view
from graphthink.eval.judge import judge
from graphthink.eval.virtualhome import vh_tasks
from graphthink.models import planner_for, retrieval_rows
from graphthink.planner.rerank import Reranker


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--k", type=int, default=5)
    ap.add_argument("--report", default=None, help="a report whose plans are the model's own (results.json)")
    args = ap.parse_args()
    domain = load_domain("domains/virtualhome.gt")
    rows = retrieval_rows(planner_for(domain.name))
    if not rows:
        raise SystemExit("the VirtualHome planner ships no retrieval.jsonl")
    own = {}
    if args.report:
        res = json.loads((Path(args.report) / "results.json").read_text(encoding="utf-8"))
        own = {j["id"]: j["success"] for j in next(iter(res.values()))["judgements"]}
    _, test = vh_tasks()
    rerank = Reranker(rows, args.k)
    top1 = any_k = with_own = 0
    for task in test:
        env, initial = planner_view(domain, task)
        found = rerank.candidates(domain, task.instruction, env, initial)
        wins = [judge(domain, task, list(c)).success for c in found]
        top1 += bool(wins and wins[0])
        any_k += any(wins)
        with_own += any(wins) or own.get(task.id, False)
    n = len(test)
    print(f"{n} test tasks, {len(rows)} solved tasks to retrieve from")
    print(f"the most similar verified plan copied: {100 * top1 / n:.1f} %")
    print(f"one of the {args.k} most similar plans: {100 * any_k / n:.1f} %")
    if own:
        print(f"the model's own plan or one of them: {100 * with_own / n:.1f} %")


if __name__ == "__main__":
    main()
