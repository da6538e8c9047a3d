"""`graphthink plan`: plan one instruction over a scene's objects; print the plan, its verification and timing."""

from __future__ import annotations

import argparse
import json
import os
import sys

from gtdomain.prompts import STRATEGIES


def register(subparsers) -> None:
    p = subparsers.add_parser("plan", help="plan one instruction with the LLM planner",
                              description=__doc__.split(":", 1)[1].strip())
    p.add_argument("--domain", default=None, help="a .gt file, build dir or IR JSON (default: domains/alfred.gt)")
    p.add_argument("--instruction", required=True, help="the natural-language instruction")
    p.add_argument("--objects", required=True,
                   help="scene objects: Apple,Knife,CounterTop,... (split into meta-classes by the domain) "
                        "or a JSON file ({metaclass: [names]} or a list of names)")
    p.add_argument("--strategy", choices=STRATEGIES, default=None,
                   help="prompting strategy (default: the model's own: compact for the shipped planner, "
                        "task_graph for --model base)")
    p.add_argument("--constrained", action="store_true", help="graph-constrained decoding (xgrammar)")
    p.add_argument("--state-aware", action="store_true",
                   help="state-aware constrained decoding: only subtasks whose preconditions hold (implies "
                        "--constrained)")
    p.add_argument("--no-verify", action="store_true", help="skip the verify -> feedback -> correct loop")
    p.add_argument("--max-iterations", type=int, default=3, help="generations at most, first one included")
    p.add_argument("--max-new-tokens", type=int, default=192)
    p.add_argument("--backend", default="transformers", help="'transformers' or an OpenAI-compatible base URL")
    p.add_argument("--model", default=None,
                   help="the domain's trained planner (default: models/graphthink-virtualhome-135m for "
                        "virtualhome.gt, else models/graphthink-alfred-135m), 'base' for the untrained "
                        "SmolLM2-135M-Instruct, or a local HF model / LoRA adapter directory")
    p.add_argument("--threads", type=int, default=1,
                   help="torch threads for the local model (default 1; 2 plans ~1.3x faster on an idle 2-core CPU)")
    p.add_argument("--examples", default=None, help="training JSONL for few_shot/rag examples")
    p.add_argument("--retriever", choices=("bm25", "embedding"), default="bm25", help="rag retrieval")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object {plan, checks: {graph, objects, state, goal}, task, goal_unmet, "
                        "errors, iterations, seconds}")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from graphthink.domain import load_domain
    from graphthink.instructions import MAX_INSTRUCTION_CHARS, check_plan
    from graphthink.planner import Planner, Reranker, is_local, load_examples, load_objects, make_backend

    if args.max_iterations < 1:
        print("graphthink plan: error: --max-iterations must be at least 1", file=sys.stderr)
        return 2
    if not args.instruction.strip() or len(args.instruction) > MAX_INSTRUCTION_CHARS:
        print(f"graphthink plan: error: --instruction must be 1 to {MAX_INSTRUCTION_CHARS:,} characters "
              f"(got {len(args.instruction.strip()):,})", file=sys.stderr)
        return 2
    if not 1 <= args.max_new_tokens <= MAX_NEW_TOKENS:
        print(f"graphthink plan: error: --max-new-tokens must be 1 to {MAX_NEW_TOKENS}", file=sys.stderr)
        return 2
    if not 1 <= args.threads <= (os.cpu_count() or 1):
        print(f"graphthink plan: error: --threads must be 1 to {os.cpu_count() or 1} (this machine's CPUs), "
              f"not {args.threads}", file=sys.stderr)
        return 2
    domain = load_domain(args.domain)
    env = load_objects(domain, args.objects)
    from graphthink.models import card_count, default_strategy, planner_for, retrieval_rows

    local = is_local(args.backend)
    model = args.model or (planner_for(domain.name) if local else None)
    examples = load_examples(args.examples) if args.examples else retrieval_rows(model)
    backend = make_backend(args.backend, model, threads=args.threads)
    strategy = args.strategy or default_strategy(model)
    # a planner that ships its solved training tasks reranks against them (its card's rerank_k; rerank.py)
    shown, solved = card_count(model, "rerank_k", 0) if local else 0, retrieval_rows(model)
    planner = Planner(domain, backend, strategy=strategy, constrained=args.constrained, state_aware=args.state_aware,
                      verify=not args.no_verify, max_iterations=args.max_iterations,
                      max_new_tokens=args.max_new_tokens, examples=examples, k=card_count(model, "examples_k", 3),
                      retriever=args.retriever, rerank=Reranker(solved, shown) if shown and solved else None)
    result = planner.plan(args.instruction, env)
    checks = check_plan(domain, args.instruction, env, result.plan)
    code = 0 if checks.passed else 1
    if args.json:
        print(json.dumps({"plan": [s.text() for s in result.plan], **checks.to_json(domain),
                          "errors": [e.to_dict() for e in result.errors], "iterations": result.iterations,
                          "seconds": round(result.seconds, 3)}))
        return code
    print("plan:")
    for i, step in enumerate(result.plan, 1):
        print(f"  {i}. {step.text()}")
    if not result.plan:
        print("  (no steps)")
    print("checks:")
    print(f"  graph:   {_word(checks.graph)} (subtasks, arguments, task-graph transitions)")
    print(f"  objects: {_word(checks.objects)} (every argument is a scene object of its meta-class)")
    print(f"  state:   {_word(checks.state)} (every precondition holds when its step runs)")
    if checks.task is None:
        print(f"  goal:    not checked (the instruction matches no task template of domain {domain.name})")
    else:
        goal = ", ".join(checks.task.goal_text(domain))
        detail = f"; not holding: {', '.join(checks.goal_unmet)}" if checks.goal_unmet else ""
        print(f"  goal:    {checks.goal.replace('_', ' ')} ({checks.task.task}: {goal}{detail})")
    for err in result.errors:
        print(f"  - [{err.kind}] {err.feedback()}")
    print(f"iterations: {result.iterations}, seconds: {result.seconds:.2f}")
    return code


MAX_NEW_TOKENS = 4096


def _word(ok: bool) -> str:
    return "passed" if ok else "FAILED"
