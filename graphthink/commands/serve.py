"""`graphthink serve`: an OpenAI-compatible chat-completions server over the local model (FastAPI on uvicorn).

POST /v1/chat/completions {model?, messages, max_tokens (1-1024), temperature (0-2), grammar?} and GET
/v1/models, GET /health, on loopback by default. `grammar` (EBNF, as llama.cpp's server takes it) constrains
decoding. Requests are validated field by field (400 with the field named); concurrent requests are batched
into one generation call; a body must arrive within --body-timeout (else 408) and an answer within
--request-timeout (else 504). Limits: docs/planner.md, "graphthink serve".
"""

from __future__ import annotations

import argparse
import socket
import sys


def register(subparsers) -> None:
    p = subparsers.add_parser("serve", help="serve the local model over an OpenAI-compatible HTTP API",
                              description=__doc__.split(":", 1)[1].strip())
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=8765, help="TCP port (0: any free port, printed at start)")
    p.add_argument("--model", default=None, help="local HF model dir (default: bundled SmolLM2-135M-Instruct)")
    p.add_argument("--max-batch", type=int, default=8, help="requests decoded in one generation call at most")
    p.add_argument("--batch-window", type=float, default=0.02, help="seconds to wait for requests to batch")
    p.add_argument("--body-timeout", type=float, default=10.0, help="seconds for a request body to arrive")
    p.add_argument("--request-timeout", type=float, default=120.0, help="seconds for an answer (queue included)")
    p.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    p.set_defaults(run=run)


def _check(args: argparse.Namespace) -> str | None:
    if not 0 <= args.port <= 65535:
        return f"--port {args.port}: must be 0 to 65535"
    if not 1 <= args.max_batch <= 64:
        return f"--max-batch {args.max_batch}: must be 1 to 64"
    for name in ("batch_window", "body_timeout", "request_timeout"):
        if not 0 < getattr(args, name) <= 3600:
            return f"--{name.replace('_', '-')} {getattr(args, name)}: must be above 0 and at most 3600 seconds"
    return None


def run(args: argparse.Namespace) -> int:
    problem = _check(args)
    if problem:
        print(f"graphthink serve: error: {problem}", file=sys.stderr)
        return 2
    try:
        sock = socket.create_server((args.host, args.port))
    except OSError as err:
        print(f"graphthink serve: error: cannot listen on {args.host}:{args.port} ({err.strerror})", file=sys.stderr)
        return 2
    import uvicorn

    from graphthink.planner.backends import TransformersBackend
    from graphthink.server import ServeConfig, create_app

    # contract_prefix=None: the planner's early stop (an answer that cannot start with <think>) is for the
    # planner's own calls, not for a general chat server's answers.
    backend = TransformersBackend(args.model, threads=args.threads, contract_prefix=None)
    config = ServeConfig(body_timeout_s=args.body_timeout, request_timeout_s=args.request_timeout,
                         max_batch=args.max_batch, batch_window_s=args.batch_window)
    app = create_app(backend, backend.model_name, config)
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", timeout_keep_alive=5, limit_concurrency=512,
                                           timeout_graceful_shutdown=5, access_log=False))
    host, port = sock.getsockname()[:2]
    print(f"serving {backend.model_name} on http://{host}:{port}/v1", flush=True)
    server.run(sockets=[sock])
    return 0
