"""`graphthink plan`: plan one instruction over a scene's objects; print the plan, its verification and timing."""

from __future__ import annotations

import argparse
import json
import sys

from compiler.backends.prompt import STRATEGIES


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
    p.add_argument("--model", default=None, help="local HF model dir (default: bundled SmolLM2-135M-Instruct)")
    p.add_argument("--examples", default=None, help="training JSONL for few_shot/rag examples")
    p.add_argument("--retriever", choices=("bm25", "embedding"), default="bm25", help="rag retrieval")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object {plan, valid, errors, iterations, seconds}")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from graphthink.domain import load_domain
    from graphthink.planner import Planner, load_examples, load_objects, make_backend

    if args.max_iterations < 1:
        print("graphthink plan: error: --max-iterations must be at least 1", file=sys.stderr)
        return 2
    domain = load_domain(args.domain)
    env = load_objects(domain, args.objects)
    examples = load_examples(args.examples) if args.examples else None
    backend = make_backend(args.backend, args.model)
    from graphthink.models import default_strategy

    strategy = args.strategy or default_strategy(args.model)
    planner = Planner(domain, backend, strategy=strategy, constrained=args.constrained, state_aware=args.state_aware,
                      verify=not args.no_verify, max_iterations=args.max_iterations,
                      max_new_tokens=args.max_new_tokens, examples=examples, retriever=args.retriever)
    result = planner.plan(args.instruction, env)
    if args.json:
        print(json.dumps(result.to_json()))
        return 0 if result.valid else 1
    print("plan:")
    for i, step in enumerate(result.plan, 1):
        print(f"  {i}. {step.text()}")
    if not result.plan:
        print("  (no steps)")
    status = "valid" if result.valid else ("graph-valid, state errors" if result.graph_ok else "INVALID")
    print(f"verification: {status}")
    for err in result.errors:
        print(f"  - [{err.kind}] {err.feedback()}")
    print(f"iterations: {result.iterations}, seconds: {result.seconds:.2f}")
    return 0 if result.valid else 1
