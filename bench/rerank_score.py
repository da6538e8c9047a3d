"""Reranking's scorer against what one would write first, side by side on the same candidate pools: the
log-probability of each answer after the prompt from `TransformersBackend.score` (the prompt's KV cache kept
from decoding; the answers' common beginning runs once, each answer's own tokens on the same cache) and from one
full forward of prompt + answer per candidate (the reference). Pools: the shipped VirtualHome planner's plan
(from a report) and the retrieved plans of each test task, as `graphthink eval --env virtualhome` builds them.

    python bench/rerank_score.py --report bench/results/vh_rerank/rerank5 [--n 20]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import torch

from graphthink.domain import load_domain
from graphthink.envs.virtualhome.evaluate import planner_view
from graphthink.eval.virtualhome import vh_tasks
from graphthink.models import card_count, planner_for, retrieval_rows
from graphthink.plan import Step, format_answer
from graphthink.planner import make_backend
from graphthink.planner.prompting import PromptBuilder
from graphthink.planner.rerank import Reranker


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--report", required=True, help="a VirtualHome report whose plans are the model's own")
    ap.add_argument("--n", type=int, default=20, help="test tasks (the first n of the split)")
    args = ap.parse_args()
    torch.set_num_threads(1)
    domain = load_domain("domains/virtualhome.gt")
    model = planner_for(domain.name)
    rows = retrieval_rows(model)
    path = Path(args.report) / "results.json"
    try:
        res = json.loads(path.read_text(encoding="utf-8"))
        own = {j["id"]: j["plan"] for j in next(iter(res.values()))["judgements"]}
    except (OSError, ValueError, KeyError, TypeError, AttributeError, StopIteration) as err:
        raise SystemExit(f"rerank_score: error: {path}: not a `graphthink eval --env virtualhome` report "
                         f"({err.__class__.__name__}); make one with `graphthink eval --env virtualhome "
                         "--planner llm --state-aware --report DIR`") from None
    backend = make_backend(None, model)
    prompts = PromptBuilder(domain, "compact")
    rerank = Reranker(rows, card_count(model, "rerank_k", 5))
    pools = []
    for task in vh_tasks()[1][:args.n]:
        env, initial = planner_view(domain, task)
        mine = tuple(Step.parse(s) for s in own.get(task.id, ()))
        pool = rerank.pool(mine or None, domain, task.instruction, env, initial)
        pools.append((prompts.build(task.instruction, env), [format_answer(list(c)) for c in pool]))
    backend.score(*pools[0])  # warm-up
    backend.score_each(*pools[0])
    timed = {"score": 0.0, "reference": 0.0}
    scores: dict[str, list[list[float]]] = {"score": [], "reference": []}
    for prompt, answers in pools:
        backend.score(prompt, answers[:1])  # the planner scores right after decoding: its prompt is cached
        for name, fn in (("score", backend.score), ("reference", backend.score_each)):
            t0 = time.perf_counter()
            scores[name].append(fn(prompt, answers))
            timed[name] += time.perf_counter() - t0
    answers = sum(len(a) for _, a in pools)
    same = sum(max(range(len(a)), key=a.__getitem__) == max(range(len(b)), key=b.__getitem__)
               for a, b in zip(scores["score"], scores["reference"], strict=True))
    diff = max(abs(x - y) for a, b in zip(scores["score"], scores["reference"], strict=True)
               for x, y in zip(a, b, strict=True))
    print(f"{len(pools)} pools, {answers} answers, 1 torch thread; the prompt cached for score, as in the planner")
    for name, secs in timed.items():
        print(f"{name:>9}: {secs / len(pools):.3f} s a pool")
    print(f"reference / score: {timed['reference'] / timed['score']:.2f}x; the same choice in {same} of "
          f"{len(pools)} pools; largest difference of a score {diff:.2g} nats")


if __name__ == "__main__":
    main()
