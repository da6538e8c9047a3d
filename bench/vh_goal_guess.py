"""A goal read off the instruction, tried on the validation fold (bench/vh_fold.py) as a reranking chooser.

The pools hold a plan that reaches the goal far more often than the generator's likelihood picks one (test split,
k 5: 89 of 105 against 75), and what tells them apart is the task's end state (sit or lie on the sofa, the lamp or
the ceiling light, the computer switched off). This script trains a second adapter to write that end state from
the instruction alone, as class-level conditions (`SITTING(character); ON(character, couch)`), on the goals of the
fit rows' tasks (EAI's annotation, or the goal derived from the program's effect). Each candidate of a pool is then
run in the simulator and scored by the share of the guessed conditions its final state meets, beside the sum:

    python bench/vh_goal_guess.py rows --rows runs/vh-fold/fit.jsonl --out runs/vh-goal/fit_goals.jsonl
    graphthink train --stage sft --dataset runs/vh-goal/fit_goals.jsonl --config configs/sft_goal_guess_cpu.yaml \\
        --output runs/vh-goal/sft
    python bench/vh_goal_guess.py score --model runs/vh-goal/sft/adapter --pools runs/vh-fold/pools_k10.json \\
        --out runs/vh-goal/pools_k10.json
    python bench/vh_goal_guess.py table --pools runs/vh-goal/pools_k10.json

No goal annotation reaches the guess: the adapter reads the instruction as the planner is given it (the task's
name and description); the goals it learns from are the train side's.
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Mapping, Sequence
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

QUESTION = "Which conditions hold when the task is done?"
_CONDITION = re.compile(r"([A-Za-z_|]+)\(([^()]*)\)")
Condition = tuple[str, tuple[str, ...]]  # ("ON", ("character", "couch")), ("action", ("DRINK",))


def goal_prompt(instruction: str) -> str:
    return f"Task: {instruction}\n{QUESTION}"


def text_of(conditions: Sequence[Condition]) -> str:
    """The guesser's answer: `SITTING(character); ON(character, couch); action(DRINK)`."""
    return "; ".join(f"{name}({', '.join(args)})" for name, args in conditions)


def parse_conditions(text: str) -> tuple[Condition, ...]:
    """The conditions written in `text` (as `text_of` writes them), each once; anything else is ignored."""
    found = ((name, tuple(a.strip() for a in args.split(","))) for name, args in _CONDITION.findall(text))
    return tuple(dict.fromkeys(c for c in found if all(c[1])))


def goal_conditions(vh_goal: Mapping, graph: Mapping) -> tuple[Condition, ...]:
    """An EAI goal over the instances of `graph` as class-level conditions, each once, in one order whatever the
    goal's: states `STATE(class)`, relations `RELATION(class, class)`, then actions `action(A|B)`, each sorted."""
    from graphthink.envs.virtualhome.resources import identifier

    classes = {n["id"]: identifier(n["class_name"]) for n in graph["nodes"]}
    out = {(x["state"], (classes[x["id"]],)) if "state" in x else
           (x["relation_type"], (classes[x["from_id"]], classes[x["to_id"]])) for x in vh_goal["goal"]}
    out |= {("action", (a,)) for a in vh_goal.get("actions", ())}
    return tuple(sorted(out, key=lambda c: (c[0] == "action", len(c[1]), text_of([c]))))


def share_met(conditions: Sequence[Condition], graph: Mapping, script: Sequence[str]) -> float:
    """The share of `conditions` a final `graph`, after the executed `script` lines (`[DRINK] <cup> (7)`), meets
    at class level (0 for none)."""
    from graphthink.envs.virtualhome.resources import identifier

    if not conditions:
        return 0.0
    classes = {n["id"]: identifier(n["class_name"]) for n in graph["nodes"]}
    states = {(classes[n["id"]], s) for n in graph["nodes"] for s in n.get("states", ())}
    edges = {(e["relation_type"], classes[e["from_id"]], classes[e["to_id"]]) for e in graph["edges"]}
    done = {line.split("]", 1)[0].lstrip("[") for line in script}
    met = 0
    for name, args in conditions:
        if name == "action":
            met += any(a in done for a in args[0].split("|"))
        elif len(args) == 1:
            met += (args[0], name) in states
        elif len(args) == 2:
            met += (name, *args) in edges
    return met / len(conditions)


def goal_rows(rows_path: Path) -> list[dict]:
    """Replanner-kind rows (instruction -> its task's goal as conditions), one per distinct instruction and goal
    among the train-side rows of `rows_path` (a reordered plan's row is its task again)."""
    from graphthink.datasets.virtualhome_rows import train_side_task

    out: dict[tuple[str, str], dict] = {}
    for row in load_rows(rows_path):
        task = train_side_task(row["id"])
        if task is None:
            raise SystemExit(f"vh_goal_guess: error: {rows_path}: {row['id']} is not a train-side row; the "
                             "guesser learns from train-side goals only")
        answer = text_of(goal_conditions(task.goal, task.init_graph()))
        if answer:
            out.setdefault((row["instruction"], answer), {"kind": "replan", "id": f"{row['id']}#goal",
                                                         "prompt": goal_prompt(row["instruction"]),
                                                         "answer": answer})
    return list(out.values())


def score(model: str, pools: list[Pool], fold: Path, threads: int) -> list[Pool]:
    """Each pool with `guess` (the guesser's greedy answer), `guess_logp` (its log-probability: how sure the
    guesser is), `met` (the share of the guess each candidate's run in the simulator meets; 0 for a candidate that
    does not execute) and `exact` (whether the guess is the task's goal as `goal_conditions` reads it: for the
    table only, never read by a chooser)."""
    from tqdm import tqdm

    from graphthink.datasets.virtualhome_rows import train_row_source, train_side_task
    from graphthink.domain import load_domain
    from graphthink.envs.virtualhome.goals import Goal
    from graphthink.envs.virtualhome.runner import run_plan
    from graphthink.eval.virtualhome import vh_tasks
    from graphthink.plan import Step
    from graphthink.planner.backends import TransformersBackend
    from graphthink.replanning.prompt import replan_messages

    held = {(train_row_source(r["id"]), r["id"].rsplit("-", 1)[1]): r["id"]
            for r in base_rows(fold / "held_out.jsonl")} if (fold / "held_out.jsonl").is_file() else {}
    test = {t.id: t for t in vh_tasks()[1]} if any(t["kind"] == "test" for t in pools) else {}
    domain = load_domain("domains/virtualhome.gt")
    backend = TransformersBackend(model, threads=threads, contract_prefix=None)  # free text, not a plan contract
    out = []
    for t in tqdm(pools, desc="goal guesses", unit="task"):
        task = test[t["id"]] if t["kind"] == "test" else train_side_task(held[(t["id"], t["kind"])])
        messages = replan_messages(goal_prompt(task.instruction))
        guess = parse_conditions(backend.generate([messages], 96)[0])
        graph = task.init_graph()
        met = []
        for cand in t["pool"]:
            run = run_plan(domain, [Step.parse(s) for s in cand], graph, Goal())
            met.append(share_met(guess, run.final_graph, run.script) if run.executable else 0.0)
        out.append({**t, "guess": text_of(guess), "met": met,
                    "guess_logp": backend.score(messages, [text_of(guess)])[0] if guess else -1e9,
                    "exact": set(guess) == set(goal_conditions(task.goal, graph))})
    return out


WEIGHTS = (1.0, 2.0, 5.0, 10.0, 20.0)


def with_guess(w: float):
    """sum of the generator's log-probs + w x the share of the guessed goal met."""
    return lambda t, i: t["score"][i] + w * t["met"][i]


SURE = (-0.5, -1.0, -2.0, -3.0, -5.0)


def when_sure(floor: float):
    """most of the guess met, then sum, where the guesser's log-probability of its guess is at least `floor`;
    elsewhere the sum alone."""
    return lambda t, i: (t["met"][i] if t["guess_logp"] >= floor else 0.0, t["score"][i])


def table(pools: list[Pool], ks: tuple[int, ...] = (5, 10)) -> str:
    choosers = {"sum (shipped)": lambda t, i: t["score"][i],
                "most of the guess met, then sum": lambda t, i: (t["met"][i], t["score"][i]),
                **{f"sum + {w} x guess met": with_guess(w) for w in WEIGHTS},
                **{f"guess first where log p(guess) >= {f}": when_sure(f) for f in SURE}}
    exact = sum(bool(t.get("exact")) for t in pools)
    lines = [f"{len(pools)} tasks" + (f"; the guess is the goal exactly on {exact}" if exact else ""),
             "| chooser | " + " | ".join(f"k {k}" for k in ks) + " |", "|---|" + "---|" * len(ks)]
    return "\n".join(lines + chooser_rows(pools, choosers, ks))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("rows", help="the train-side rows' goals, as replanner-kind SFT rows")
    r.add_argument("--rows", type=Path, required=True, help="train-side rows (a fold's fit.jsonl, or all)")
    r.add_argument("--out", type=Path, required=True)
    add_score_and_table(sub, "add the guessed goal and the share each candidate meets to pools",
                        "choosers with the guessed goal, at k 5 and 10")
    args = ap.parse_args()
    if args.cmd in ("rows", "score") and args.out.exists():
        raise SystemExit(f"vh_goal_guess: error: {args.out} exists; name a new --out file")
    if args.cmd == "rows":
        if not args.rows.is_file():
            raise SystemExit(f"vh_goal_guess: error: {args.rows} not found (bench/vh_fold.py split writes fit.jsonl)")
        rows = goal_rows(args.rows)
        write_jsonl(rows, args.out)
        print(f"{len(rows)} rows")
    else:
        score_or_table(args, "vh_goal_guess", score, table, "met", "guessed goals")


if __name__ == "__main__":
    main()
