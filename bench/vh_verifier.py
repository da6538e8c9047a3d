"""A learned judge of VirtualHome plans, tried on the validation fold (bench/vh_fold.py) as a reranking chooser.

The generator is trained on good plans only, so its likelihood cannot say that a plan misses a step the task
needs. This script trains a second adapter on judged plans of the fit rows' tasks: for each fit row's task, its
own program and the plans of the most similar other programs that verify in its scene, each judged in the
simulator against that task's goal (yes / no). Its verdict (log p(yes) - log p(no)) then scores the held-out
pools, beside the generator's:

    python bench/vh_verifier.py rows --fold runs/vh-fold --out runs/vh-ver/fit_verdicts.jsonl
    graphthink train --stage sft --dataset runs/vh-ver/fit_verdicts.jsonl --config configs/sft_verifier_cpu.yaml \\
        --output runs/vh-ver/sft
    python bench/vh_verifier.py score --model runs/vh-ver/sft/adapter --pools runs/vh-fold/pools_k10.json \\
        --out runs/vh-ver/pools_k10.json
    python bench/vh_verifier.py table --pools runs/vh-ver/pools_k10.json
"""

from __future__ import annotations

import argparse
import random
from itertools import islice
from pathlib import Path

from rerank_choosers import Pool
from vh_fold import (
    add_score_and_table,
    base_rows,
    chooser_rows,
    load_rows,
    score_or_table,
    write_jsonl,
)

QUESTION = "Does this plan do the task? Answer yes or no."


def verdict_prompt(instruction: str, steps: list[str]) -> str:
    """What the judge reads: the task as the user gave it and a plan, one step a line."""
    plan = "\n".join(f"{n}. {s}" for n, s in enumerate(steps, 1))
    return f"Task: {instruction}\nPlan:\n{plan}\n{QUESTION}"


def judged_rows(fold: Path, k: int, seed: int, ratio: float) -> list[dict]:
    """Replanner-kind rows (prompt, answer yes/no) from the fit rows' tasks: each task's own plan and the plans of
    its `k` most similar other programs that verify in its scene, judged there; at most `ratio` noes per yes."""
    from tqdm import tqdm

    from graphthink.datasets.virtualhome_rows import train_side_task
    from graphthink.domain import load_domain
    from graphthink.envs.virtualhome.evaluate import planner_view
    from graphthink.eval.judge import judge
    from graphthink.plan import Step
    from graphthink.planner.prompting import RETRIEVERS, Example, distinct
    from graphthink.planner.verify import verify_steps
    from graphthink.training.data import source_group

    domain = load_domain("domains/virtualhome.gt")
    fit = load_rows(fold / "fit.jsonl")
    groups = [source_group(r) for r in fit]
    index = RETRIEVERS["bm25"]([Example(r["instruction"], tuple(r["gt_plan"])) for r in fit])
    yes, no = [], []
    for row, group in tqdm(list(zip(fit, groups, strict=True)), desc="judged plans", unit="row"):
        task = train_side_task(row["id"])
        if task is None:
            continue
        env, initial = planner_view(domain, task)
        near = islice(distinct(index.ranked(row["instruction"]), groups.__getitem__, (group,)), k)
        plans = {tuple(row["gt_plan"]): None}
        for i in near:
            steps = tuple(Step.parse(s) for s in fit[i]["gt_plan"])
            if all(steps) and verify_steps(domain, steps, env, initial).valid:
                plans.setdefault(tuple(fit[i]["gt_plan"]), None)
        for plan in plans:
            won = judge(domain, task, [Step.parse(s) for s in plan]).success
            (yes if won else no).append({"kind": "replan", "id": f"{row['id']}#{len(yes) + len(no)}",
                                         "prompt": verdict_prompt(row["instruction"], list(plan)),
                                         "answer": "yes" if won else "no"})
    rng = random.Random(seed)
    rng.shuffle(no)
    return yes + no[:int(ratio * len(yes))]


def score(model: str, pools: list[Pool], fold: Path, threads: int) -> list[Pool]:
    """Each pool with `verdict`: the judge's log p(yes) - log p(no) for each candidate after the task's
    instruction as the planner is given it (a held-out row's, or a test task's)."""
    from tqdm import tqdm

    from graphthink.datasets.virtualhome_rows import train_row_source
    from graphthink.eval.virtualhome import vh_tasks
    from graphthink.planner import make_backend
    from graphthink.replanning.prompt import replan_messages

    said = {(train_row_source(r["id"]), r["id"].rsplit("-", 1)[1]): r["instruction"]
            for r in base_rows(fold / "held_out.jsonl")} if (fold / "held_out.jsonl").is_file() else {}
    if any(t["kind"] == "test" for t in pools):
        said |= {(task.id, "test"): task.instruction for task in vh_tasks()[1]}
    backend = make_backend(None, model, threads=threads)
    out = []
    for t in tqdm(pools, desc="verdicts", unit="task"):
        instruction = said[(t["id"], t["kind"])]
        verdicts = []
        for cand in t["pool"]:
            y, n = backend.score(replan_messages(verdict_prompt(instruction, cand)), ["yes", "no"])
            verdicts.append(y - n)
        out.append({**t, "verdict": verdicts})
    return out


WEIGHTS = (0.5, 1.0, 2.0, 5.0, 10.0)


def with_verdict(w: float):
    """sum of the generator's log-probs + w x the judge's verdict."""
    return lambda t, i: t["score"][i] + w * t["verdict"][i]


def table(pools: list[Pool], ks: tuple[int, ...] = (5, 10)) -> str:
    choosers = {"sum (shipped)": lambda t, i: t["score"][i],
                "verdict alone": lambda t, i: t["verdict"][i],
                "verdict > 0 first, then sum": lambda t, i: (t["verdict"][i] > 0, t["score"][i]),
                **{f"sum + {w} x verdict": with_verdict(w) for w in WEIGHTS}}
    lines = [f"{len(pools)} tasks", "| chooser | " + " | ".join(f"k {k}" for k in ks) + " |",
             "|---|" + "---|" * len(ks)]
    return "\n".join(lines + chooser_rows(pools, choosers, ks))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("rows", help="judged plans of the fit rows' tasks, as replanner-kind SFT rows")
    r.add_argument("--fold", type=Path, default=Path("runs/vh-fold"))
    r.add_argument("--k", type=int, default=10)
    r.add_argument("--ratio", type=float, default=2.0, help="noes kept per yes")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--out", type=Path, required=True)
    add_score_and_table(sub, "add the judge's verdicts to held-out pools (bench/vh_fold.py pools)",
                        "choosers with the verdict, at k 5 and 10")
    args = ap.parse_args()
    if args.cmd in ("rows", "score") and args.out.exists():
        raise SystemExit(f"vh_verifier: error: {args.out} exists; name a new --out file")
    if args.cmd == "rows":
        if not (args.fold / "fit.jsonl").is_file():
            raise SystemExit(f"vh_verifier: error: {args.fold / 'fit.jsonl'} not found (bench/vh_fold.py split "
                             "writes it)")
        rows = judged_rows(args.fold, args.k, args.seed, args.ratio)
        write_jsonl(rows, args.out)
        print(f"{sum(x['answer'] == 'yes' for x in rows)} yes, {sum(x['answer'] == 'no' for x in rows)} no")
    else:
        score_or_table(args, "vh_verifier", score, table, "verdict", "verdicts")


if __name__ == "__main__":
    main()
