"""How reranking chooses, against other ways to choose from the same pools (BENCHMARKS.md, VirtualHome,
"Twenty-fourth session"). For each test task the pool is the model's own plan (from a `--rerank 0` report) and
the k most similar retrieved plans that verify in the scene, as the planner builds it. Each candidate is judged in
the simulator and scored by the shipped model after the planner's prompt (the sum of the answer's log-probs, as
the planner scores it) and after the same prompt with an empty instruction. The choosers are then read off:

- sum: the planner's own rule; mean: the sum over the answer's tokens;
- pmi a: sum - a x (the score without the instruction), which favours what the instruction adds;
- consensus: no model, the candidate most like the others (Dice over steps, or the longest common subsequence).

    python bench/rerank_choosers.py --report out/k0 --pools out/pools.json      # builds the pools (~20 min)
    python bench/rerank_choosers.py --pools out/pools.json                         # the table from stored pools
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from collections.abc import Callable
from pathlib import Path

from compiler.atomic import write_file

Pool = dict  # {"id", "pool": [[step text]], "wins": [bool], "score": [float], "null": [float], "ntok": [int]}


def build(report: Path, k: int, n: int | None) -> list[Pool]:
    """The pools of the first `n` test tasks, judged and scored (the planner's prompt, and without instruction)."""
    import torch

    from graphthink.domain import load_domain
    from graphthink.envs.virtualhome.evaluate import planner_view
    from graphthink.eval.judge import judge
    from graphthink.eval.virtualhome import vh_tasks
    from graphthink.models import planner_for, retrieval_rows
    from graphthink.plan import Step, format_answer
    from graphthink.planner import make_backend
    from graphthink.planner.prompting import PromptBuilder
    from graphthink.planner.rerank import Reranker

    torch.set_num_threads(2)
    res = json.loads((report / "results.json").read_text(encoding="utf-8"))
    own = {j["id"]: j["plan"] for j in next(iter(res.values()))["judgements"]}
    domain = load_domain("domains/virtualhome.gt")
    model = planner_for(domain.name)
    backend, prompts = make_backend(None, model), PromptBuilder(domain, "compact")
    rerank = Reranker(retrieval_rows(model), k)
    pools = []
    for task in vh_tasks()[1][:n]:
        env, initial = planner_view(domain, task)
        mine = tuple(s for s in map(Step.parse, own.get(task.id, ())) if s) or None
        pool = rerank.pool(mine, domain, task.instruction, env, initial)
        answers = [format_answer(list(c)) for c in pool]
        pools.append({
            "id": task.id, "own": mine is not None, "pool": [[s.text() for s in c] for c in pool],
            "wins": [judge(domain, task, list(c)).success for c in pool],
            "score": backend.score(prompts.build(task.instruction, env), answers) if answers else [],
            "null": backend.score(prompts.build("", env), answers) if answers else [],
            "ntok": [len(backend.tok(a, add_special_tokens=False).input_ids) + 1 for a in answers]})
    return pools


def dice(a: list[str], b: list[str]) -> float:
    ca, cb = Counter(a), Counter(b)
    return 2 * sum((ca & cb).values()) / ((len(a) + len(b)) or 1)


def lcs(a: list[str], b: list[str]) -> float:
    row = [0] * (len(b) + 1)
    for x in a:
        prev, row = row, [0]
        for j, y in enumerate(b):
            row.append(prev[j] + 1 if x == y else max(prev[j + 1], row[j]))
    return 2 * row[-1] / ((len(a) + len(b)) or 1)


def pmi(a: float) -> Callable[[Pool, int], float]:
    return lambda t, i: t["score"][i] - a * t["null"][i]


def consensus(sim: Callable[[list[str], list[str]], float]) -> Callable[[Pool, int], float]:
    return lambda t, i: sum(sim(t["pool"][i], c) for j, c in enumerate(t["pool"]) if j != i)


CHOOSERS: dict[str, Callable[[Pool, int], float]] = {
    "sum (shipped)": lambda t, i: t["score"][i],
    "mean per token": lambda t, i: t["score"][i] / t["ntok"][i],
    **{f"pmi a={a}": pmi(a) for a in (0.1, 0.25, 0.5, 1.0)},
    "consensus, Dice": consensus(dice),
    "consensus, LCS": consensus(lcs),
}


def successes(pools: list[Pool], choose: Callable[[Pool, int], float]) -> int:
    """Tasks whose chosen candidate reaches the goal (the first of equals, as the planner breaks ties)."""
    won = 0
    for t in pools:
        if t["pool"]:
            best = max(range(len(t["pool"])), key=lambda i: (choose(t, i), -i))
            won += t["wins"][best]
    return won


def pools_problem(pools: object) -> str:
    """Why `pools` is not a pools file ("" when it is one)."""
    if not isinstance(pools, list) or not pools:
        return "expected a non-empty list of pools"
    for t in pools:
        if not isinstance(t, dict) or any(k not in t for k in ("id", "own", "pool", "wins", "score", "null", "ntok")):
            return "a pool lacks one of id, own, pool, wins, score, null, ntok"
        if not len(t["pool"]) == len(t["wins"]) == len(t["score"]) == len(t["null"]) == len(t["ntok"]):
            return f"pool {t['id']!r}: its candidates, judgements and scores differ in number"
    return ""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pools", required=True, help="the pools file: read if --report is not given, else written")
    ap.add_argument("--report", type=Path, help="a `--rerank 0` report whose plans are the model's own")
    ap.add_argument("--k", type=int, default=5)
    ap.add_argument("--n", type=int, default=None, help="the first n test tasks (default all)")
    args = ap.parse_args()
    path = Path(args.pools)
    if args.report:
        if path.exists():
            raise SystemExit(f"rerank_choosers: error: {path} exists; name a new --pools file to build")
        if not (args.report / "results.json").is_file():
            raise SystemExit(f"rerank_choosers: error: {args.report / 'results.json'} not found; make it with "
                             "`graphthink eval --env virtualhome --planner llm --state-aware --rerank 0 --report DIR`")
        pools = build(args.report, args.k, args.n)
        write_file(path, json.dumps(pools, indent=1))
    else:
        try:
            pools = json.loads(path.read_text(encoding="utf-8"))
            problem = pools_problem(pools)
        except (OSError, ValueError) as err:
            problem = err.__class__.__name__
        if problem:
            raise SystemExit(f"rerank_choosers: error: {path}: {problem}; build it with --report DIR (a "
                             "`graphthink eval --env virtualhome --rerank 0` report)")
    n = len(pools)
    print(f"{n} tasks; a winning candidate in the pool: {sum(any(t['wins']) for t in pools)}; "
          f"the model's own plan: {sum(t['wins'][0] for t in pools if t['own'])}")
    print("| chooser | tasks that reach the goal | % |\n|---|---|---|")
    for name, choose in CHOOSERS.items():
        won = successes(pools, choose)
        print(f"| {name} | {won} | {100 * won / n:.1f} |")


if __name__ == "__main__":
    main()
