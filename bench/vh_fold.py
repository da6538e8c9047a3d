"""A validation fold of the VirtualHome train side, for choosing how the planner reranks without the test split.

VirtualHome has no validation split and the shipped adapter saw every train task, so a reranking rule chosen on
the test split is chosen on the test set. This script holds out one fold of the train side's programs (a
program and its swap/reorder variants stay together, `source_group`; fold = sha1(program id) mod 5 == 0), so an
adapter trained on the other four folds (`split` writes its rows) can be judged on the held-out programs' tasks:

    python bench/vh_fold.py split --rows runs/vh-planner/data/vh_train.jsonl --out runs/vh-fold
    graphthink train --stage sft --domain domains/virtualhome.gt --dataset runs/vh-fold/fit.jsonl \\
        --config configs/sft_virtualhome_cpu.yaml --max-steps 156 --output runs/vh-fold/sft   # 3 epochs (260: 5)
    python bench/vh_fold.py pools --model runs/vh-fold/sft/adapter --out runs/vh-fold/pools_k10.json
    python bench/vh_fold.py goals --pools runs/vh-fold/pools_k10.json --out runs/vh-fold/goals_k10.json
    python bench/vh_fold.py table --pools runs/vh-fold/goals_k10.json
    python bench/vh_fold.py rescore --pools runs/vh-fold/pools_k10.json --model runs/vh-fold/sft/adapter \
        --dtype float32 --out runs/vh-fold/pools_k10_f32.json   # the same candidates scored in float32

`pools` builds, for each held-out base task (annotated or derived, no variant), what the planner chooses from
(its own plan and the k most similar retrieved plans of its training rows that verify in the scene), judges each
candidate in the simulator and scores it after the planner's prompt. `goals` adds, for each candidate, how much
of the goals of the most similar fit rows it meets (a chooser that reads the goal off solved tasks). `table`
reads choosers off the pools.
"""

from __future__ import annotations

import argparse
import hashlib
import json
from itertools import islice
from pathlib import Path

from rerank_choosers import CHOOSERS, Pool, pools_problem, successes

from compiler.atomic import write_file

FOLDS = 5


def held_out(group: str) -> bool:
    """Whether a program (`source_group`) is in the validation fold."""
    return int(hashlib.sha1(group.encode()).hexdigest(), 16) % FOLDS == 0


def split(rows_path: Path, out: Path) -> tuple[int, int]:
    """fit.jsonl (the rows of the other folds) and held_out.jsonl under `out`; (fit, held-out) row counts."""
    from graphthink.training.data import source_group

    rows = [json.loads(line) for line in rows_path.read_text(encoding="utf-8").splitlines() if line.strip()]
    out.mkdir(parents=True, exist_ok=True)
    parts = {"fit": [r for r in rows if not held_out(source_group(r))],
             "held_out": [r for r in rows if held_out(source_group(r))]}
    for name, part in parts.items():
        write_file(out / f"{name}.jsonl", "".join(json.dumps(r) + "\n" for r in part))
    return len(parts["fit"]), len(parts["held_out"])


def load_rows(path: Path) -> list[dict]:
    """The rows of a JSONL file."""
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]


def base_rows(held: Path) -> list[dict]:
    """The held-out rows of the programs' own tasks (annotated or derived goal, no swap/reorder variant)."""
    return [r for r in load_rows(held) if r["id"].endswith(("-annotated", "-derived"))]


def validation_tasks(held: Path, fit: Path) -> list:
    """The held-out programs' own tasks, less any whose instruction a fit row has (VirtualHome gives some
    programs one description)."""
    from graphthink.datasets.virtualhome_rows import train_side_task

    seen = {r["instruction"] for r in load_rows(fit)}
    rows = [r for r in base_rows(held) if r["instruction"] not in seen]
    return [t for t in map(train_side_task, (r["id"] for r in rows)) if t is not None]


def positions(rerank, instruction: str, pool: list, own: bool) -> list[int]:
    """Each candidate's retrieval position among the distinct most similar plans (1 = the most similar; 0 for
    the model's own plan, the pool's first when `own`), so a pool built at k holds the pool of any smaller k."""
    from itertools import islice

    from graphthink.plan import Step
    from graphthink.planner.prompting import distinct

    order = [tuple(Step.parse(s) for s in rerank.examples[i].steps) for i in
             islice(distinct(rerank.index.ranked(instruction), lambda i: rerank.examples[i].steps), rerank.k)]
    return [0 if own and i == 0 else order.index(tuple(c)) + 1 for i, c in enumerate(pool)]


def planner_for_pools(model: str, threads: int, dtype: str | None = None):
    """(domain, backend, planner, the solved tasks it retrieves from) as `graphthink eval --env virtualhome` plans
    with `model` (state-aware, its card's prompt and examples), the backend's weights in `dtype` (None: the
    backend's default)."""
    from graphthink.domain import load_domain
    from graphthink.models import card_count, default_strategy, retrieval_rows
    from graphthink.planner import Planner, make_backend

    backend = make_backend(None, model, threads=threads, dtype=dtype)  # a model that is not there: ModelError
    examples = retrieval_rows(model)
    if not examples:
        raise SystemExit(f"vh_fold: error: {model} has no retrieval.jsonl (the solved tasks it reranks against); "
                         "train it with a config that sets rerank_k, or copy the fit rows' retrieval.jsonl beside it")
    domain = load_domain("domains/virtualhome.gt")
    planner = Planner(domain, backend, strategy=default_strategy(model), examples=examples,
                      k=card_count(model, "examples_k", 3), state_aware=True)
    return domain, backend, planner, examples


def scores(backend, planner, instruction: str, env, answers: list[str]) -> dict[str, list[float]]:
    """`score`: each answer's log-probability after the planner's prompt; `null`: after an empty instruction."""
    if not answers:
        return {"score": [], "null": []}
    return {"score": backend.score(planner.prompts.build(instruction, env), answers),
            "null": backend.score(planner.prompts.build("", env), answers)}


def build(model: str, tasks: list, k: int, threads: int, kinds: dict[str, str]) -> list[Pool]:
    """For each task: the planner's own plan (state-aware, verified, no reranking, on the prompt the adapter was
    trained on, as `graphthink eval` prompts it) and the `k` retrieved plans that verify, each judged in the
    simulator and scored after the planner's prompt (and an empty instruction); `near` is each candidate's
    retrieval position (0: the model's own plan), `kind` the task's (`kinds`)."""
    from tqdm import tqdm

    from graphthink.envs.virtualhome.evaluate import planner_view
    from graphthink.eval.judge import judge
    from graphthink.plan import format_answer
    from graphthink.planner.rerank import Reranker

    domain, backend, planner, examples = planner_for_pools(model, threads)
    rerank = Reranker(examples, k)
    pools = []
    for task in tqdm(tasks, desc="pools", unit="task"):
        env, initial = planner_view(domain, task)
        res = planner.plan(task.instruction, env, extra_state=initial)
        own = tuple(res.plan) if res.valid else None
        pool = rerank.pool(own, domain, task.instruction, env, initial)
        answers = [format_answer(list(c)) for c in pool]
        pools.append({
            "id": task.id, "kind": kinds[task.id], "own": own is not None,
            "pool": [[s.text() for s in c] for c in pool],
            "near": positions(rerank, task.instruction, pool, own is not None),
            "wins": [judge(domain, task, list(c)).success for c in pool],
            **scores(backend, planner, task.instruction, env, answers),
            "ntok": [len(backend.tok(a, add_special_tokens=False).input_ids) + 1 for a in answers]})
    return pools


def rescore(pools: list[Pool], model: str, dtype: str, tasks: list, threads: int) -> tuple[list[Pool], list[float]]:
    """The pools with each candidate's `score` and `null` computed again by a backend with `dtype` weights (as
    `build` scores them), and how far each new score is from the stored one."""
    from tqdm import tqdm

    from graphthink.envs.virtualhome.evaluate import planner_view
    from graphthink.plan import Step, format_answer

    domain, backend, planner, _ = planner_for_pools(model, threads, dtype)
    by_id = {t.id: t for t in tasks}
    out, moved = [], []
    for t in tqdm(pools, desc=f"rescore ({dtype})", unit="task"):
        env, _ = planner_view(domain, by_id[t["id"]])
        answers = [format_answer([Step.parse(s) for s in c]) for c in t["pool"]]
        new = scores(backend, planner, by_id[t["id"]].instruction, env, answers)
        moved += [abs(a - b) for a, b in zip(new["score"], t["score"], strict=True)]
        out.append({**t, **new})
    return out, moved


def neighbour_goals(pools: list[Pool], fold: Path, m: int) -> list[Pool]:
    """Each pool with `goals`: for each candidate, the mean fraction of the goal conditions it meets in the
    simulator, over the goals of the `m` fit rows whose instructions are most like the task's (BM25, one per
    distinct plan): a chooser that reads the instruction's goal off solved tasks instead of the test task's."""
    from tqdm import tqdm

    from graphthink.datasets.virtualhome_rows import train_row_source, train_side_task
    from graphthink.domain import load_domain
    from graphthink.envs.virtualhome.goals import Goal
    from graphthink.envs.virtualhome.runner import run_plan
    from graphthink.plan import Step
    from graphthink.planner.prompting import RETRIEVERS, Example, distinct

    domain = load_domain("domains/virtualhome.gt")
    fit = load_rows(fold / "fit.jsonl")
    held = {(train_row_source(r["id"]), r["id"].rsplit("-", 1)[1]): r for r in base_rows(fold / "held_out.jsonl")}
    index = RETRIEVERS["bm25"]([Example(r["instruction"], tuple(r["gt_plan"])) for r in fit])
    out = []
    for t in tqdm(pools, desc="neighbour goals", unit="task"):
        row = held[(t["id"], t["kind"])]
        ranked = (i for i in distinct(index.ranked(row["instruction"]), lambda i: tuple(fit[i]["gt_plan"]))
                  if fit[i]["instruction"] != row["instruction"])
        solved = (train_side_task(fit[i]["id"]) for i in ranked)
        goals = [Goal.from_vh_goal(task.goal) for task in islice((s for s in solved if s is not None), m)]
        graph = train_side_task(row["id"]).init_graph()
        met = []
        for cand in t["pool"]:
            run = run_plan(domain, [Step.parse(s) for s in cand], graph, Goal())  # one run; each goal read off it
            met.append(sum(1 - len(g.unmet(run.final_graph, run.script)) / max(g.size, 1) if run.executable
                           else 0.0 for g in goals) / max(len(goals), 1))
        out.append({**t, "goals": met})
    return out


def within(pools: list[Pool], k: int) -> list[Pool]:
    """The pools a planner retrieving `k` plans would have (own plan and retrieval positions up to k)."""
    keys = ("pool", "wins", "score", "null", "ntok", "near", "goals", "verdict")
    return [{**t, **{key: [t[key][i] for i in range(len(t["pool"])) if t["near"][i] <= k] for key in keys
                     if key in t}} for t in pools]


BONUSES = (0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0)
GOAL_BONUSES = (1.0, 2.0, 5.0, 10.0, 20.0)


def step_bonus(b: float):
    """sum of the answer's log-probs + b per step: the likelihood's preference for short plans, offset."""
    return lambda t, i: t["score"][i] + b * len(t["pool"][i])


def own_bonus(b: float):
    """sum of the answer's log-probs + b for the model's own plan: trust in what it wrote, against retrieval."""
    return lambda t, i: t["score"][i] + (b if t["near"][i] == 0 else 0.0)


def goal_bonus(b: float):
    """sum of the answer's log-probs + b x the share of the neighbours' goals the candidate meets."""
    return lambda t, i: t["score"][i] + b * t["goals"][i]


def table(pools: list[Pool], ks: tuple[int, ...]) -> str:
    own = sum(t["wins"][0] for t in pools if t["own"])
    lines = [f"{len(pools)} tasks; the model's own plan reaches the goal on {own}",
             "| chooser | " + " | ".join(f"k {k}" for k in ks) + " |", "|---|" + "---|" * len(ks)]
    choosers = {**CHOOSERS, **{f"sum + {b} per step": step_bonus(b) for b in BONUSES if b},
                **{f"sum + {b} for the own plan": own_bonus(b) for b in BONUSES if b}}
    if all("goals" in t for t in pools):
        choosers |= {f"sum + {b} x neighbours' goals met": goal_bonus(b) for b in GOAL_BONUSES}
    return "\n".join(lines + chooser_rows(pools, choosers, ks))


def chooser_rows(pools: list[Pool], choosers: dict, ks: tuple[int, ...]) -> list[str]:
    """Table rows: the tasks each chooser wins at each k, after the ceiling's (a winning candidate in the pool)."""
    parts = {k: within(pools, k) for k in ks}
    rows = []
    for name, choose in [("a winning candidate (ceiling)", None), *choosers.items()]:
        won = [sum(any(t["wins"]) for t in parts[k]) if choose is None else successes(parts[k], choose) for k in ks]
        rows.append(f"| {name} | " + " | ".join(f"{w} ({100 * w / len(pools):.1f} %)" for w in won) + " |")
    return rows


def print_tables(pools: list[Pool], table) -> None:
    """`table` of all pools, then of the held-out annotated tasks alone where the pools hold others too."""
    print(table(pools))
    annotated = [t for t in pools if t.get("kind") == "annotated"]
    if annotated and len(annotated) < len(pools):
        print("\nThe held-out annotated tasks alone (a goal annotation, as the test tasks have):")
        print(table(annotated))


def read_pools(path: Path, prog: str = "vh_fold") -> list[Pool]:
    """A stored pools file, or exit with one sentence (`prog: error: ...`) on what is wrong with it."""
    try:
        pools = json.loads(path.read_text(encoding="utf-8"))
        problem = pools_problem(pools)
    except (OSError, ValueError) as err:
        problem = f"{err.__class__.__name__}: {err}"
    if problem:
        raise SystemExit(f"{prog}: error: {path}: {problem}")
    return pools


def write(pools: list[Pool], out: Path) -> None:
    write_file(out, json.dumps(pools, indent=1))


def write_jsonl(rows: list[dict], out: Path) -> None:
    """SFT rows as JSONL, written atomically (compiler.atomic; its folder made if needed)."""
    write_file(out, "".join(json.dumps(x) + "\n" for x in rows))


def add_score_and_table(sub, score_help: str, table_help: str) -> None:
    """The `score` (a second adapter's reading added to pools) and `table` subcommands a chooser script shares."""
    s = sub.add_parser("score", help=score_help)
    s.add_argument("--model", required=True)
    s.add_argument("--pools", type=Path, required=True)
    s.add_argument("--fold", type=Path, default=Path("runs/vh-fold"))
    s.add_argument("--threads", type=int, default=2)
    s.add_argument("--out", type=Path, required=True)
    t = sub.add_parser("table", help=table_help)
    t.add_argument("--pools", type=Path, required=True)


def need_fold(pools: list[Pool], path: Path, fold: Path, prog: str, names: tuple[str, ...]) -> None:
    """Held-out pools name tasks of the fold, so the fold's files `names` must be there; test pools need none."""
    files = [fold / n for n in names]
    if any(t.get("kind") != "test" for t in pools) and not all(f.is_file() for f in files):
        raise SystemExit(f"{prog}: error: {path} holds held-out pools; {' and '.join(map(str, files))} "
                         f"{'are' if len(files) > 1 else 'is'} needed (give the fold's folder as --fold)")


def score_or_table(args, prog: str, score, table, key: str, what: str) -> None:
    """What `add_score_and_table`'s subcommands do: `score` writes the pools with `score(model, pools, fold,
    threads)`'s reading added; `table` prints the choosers on pools that carry `key` (`what` names it)."""
    from graphthink.models import ModelError

    pools = read_pools(args.pools, prog)
    if args.cmd == "score":
        need_fold(pools, args.pools, args.fold, prog, ("held_out.jsonl",))
        try:
            write(score(args.model, pools, args.fold, args.threads), args.out)
        except ModelError as err:
            raise SystemExit(f"{prog}: error: {err}") from None
    else:
        if not all(key in t for t in pools):
            raise SystemExit(f"{prog}: error: {args.pools}: no {what}; make it with `score`")
        print_tables(pools, table)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("split", help="fit.jsonl and held_out.jsonl from the train side's rows")
    s.add_argument("--rows", type=Path, required=True)
    s.add_argument("--out", type=Path, required=True)
    p = sub.add_parser("pools", help="judged and scored pools (held-out tasks, or --split test)")
    p.add_argument("--model", required=True, help="the adapter (its retrieval.jsonl is what it retrieves from)")
    p.add_argument("--fold", type=Path, default=Path("runs/vh-fold"), help="split's --out (held-out tasks)")
    p.add_argument("--split", choices=("held_out", "test"), default="held_out")
    p.add_argument("--k", type=int, default=10)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", type=Path, required=True)
    g = sub.add_parser("goals", help="add to held-out pools how much of the nearest fit rows' goals each meets")
    g.add_argument("--pools", type=Path, required=True)
    g.add_argument("--fold", type=Path, default=Path("runs/vh-fold"), help="split's --out")
    g.add_argument("--m", type=int, default=5, help="fit rows whose goals are checked")
    g.add_argument("--out", type=Path, required=True)
    r = sub.add_parser("rescore", help="stored pools scored again by a backend with other weights (--dtype)")
    r.add_argument("--pools", type=Path, required=True)
    r.add_argument("--model", required=True, help="the adapter that built the pools")
    r.add_argument("--dtype", choices=("float32", "bfloat16"), required=True)
    r.add_argument("--fold", type=Path, default=Path("runs/vh-fold"), help="split's --out (held-out pools)")
    r.add_argument("--threads", type=int, default=2)
    r.add_argument("--out", type=Path, required=True)
    t = sub.add_parser("table", help="choosers on stored pools, at k 5 and 10")
    t.add_argument("--pools", type=Path, required=True)
    args = ap.parse_args()
    uses_fold = args.cmd == "goals" or (args.cmd == "pools" and args.split == "held_out")
    needed = [args.rows] if args.cmd == "split" else [args.fold / "held_out.jsonl", args.fold / "fit.jsonl"] \
        if uses_fold else []
    missing = [str(f) for f in needed if not f.is_file()]
    if missing:
        raise SystemExit(f"vh_fold: error: {', '.join(missing)} not found (split writes fit.jsonl and "
                         "held_out.jsonl from `graphthink dataset virtualhome --split train` rows)")
    if args.cmd == "split":
        there = [str(f) for f in (args.out / "fit.jsonl", args.out / "held_out.jsonl") if f.exists()]
        if there:
            raise SystemExit(f"vh_fold: error: {' and '.join(there)} already there; name a new --out folder")
        fit, held = split(args.rows, args.out)
        print(f"fit {fit} rows, held out {held}")
    elif args.cmd in ("pools", "goals", "rescore") and args.out.exists():
        raise SystemExit(f"vh_fold: error: {args.out} exists; name a new --out file")
    elif args.cmd == "pools":
        from graphthink.eval.virtualhome import vh_tasks

        train, tasks = vh_tasks()
        if args.split == "test":
            kinds = {t.id: "test" for t in tasks}
        else:
            tasks = validation_tasks(args.fold / "held_out.jsonl", args.fold / "fit.jsonl")
            annotated = {t.id for t in train}
            kinds = {t.id: "annotated" if t.id in annotated else "derived" for t in tasks}
        from graphthink.models import ModelError

        try:
            pools = build(args.model, tasks, args.k, args.threads, kinds)
        except ModelError as err:
            raise SystemExit(f"vh_fold: error: {err}") from None
        write(pools, args.out)
    elif args.cmd == "goals":
        pools = read_pools(args.pools)
        if any(t.get("kind") not in ("annotated", "derived") for t in pools):
            raise SystemExit(f"vh_fold: error: {args.pools}: goals needs held-out pools (pools without --split test)")
        write(neighbour_goals(pools, args.fold, args.m), args.out)
    elif args.cmd == "rescore":
        from graphthink.eval.virtualhome import vh_tasks
        from graphthink.models import ModelError

        pools = read_pools(args.pools)
        need_fold(pools, args.pools, args.fold, "vh_fold", ("held_out.jsonl", "fit.jsonl"))
        test = all(t.get("kind") == "test" for t in pools)
        tasks = vh_tasks()[1] if test else validation_tasks(args.fold / "held_out.jsonl", args.fold / "fit.jsonl")
        unknown = {t["id"] for t in pools} - {t.id for t in tasks}
        if unknown:
            raise SystemExit(f"vh_fold: error: {args.pools}: {len(unknown)} pools name tasks not in "
                             f"{'the test split' if test else args.fold} (e.g. {min(unknown)})")
        try:
            pools, moved = rescore(pools, args.model, args.dtype, tasks, args.threads)
        except ModelError as err:
            raise SystemExit(f"vh_fold: error: {err}") from None
        write(pools, args.out)
        print(f"{len(moved)} candidates: |new - stored score| mean {sum(moved) / max(len(moved), 1):.3f}, "
              f"max {max(moved, default=0.0):.3f} nats")
    else:
        print_tables(read_pools(args.pools), lambda part: table(part, (5, 10)))


if __name__ == "__main__":
    main()
