"""`graphthink serve`: a small OpenAI-compatible chat-completions server over the local transformers backend.

POST /v1/chat/completions {messages, max_tokens, temperature, grammar?} and GET /v1/models, on loopback by
default. `grammar` (EBNF, as llama.cpp's server takes it) constrains decoding. One request at a time.
"""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time
from http.server import BaseHTTPRequestHandler, HTTPServer

MAX_BODY = 4_000_000


def register(subparsers) -> None:
    p = subparsers.add_parser("serve", help="serve the local model over an OpenAI-compatible HTTP API",
                              description=__doc__.split(":", 1)[1].strip())
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=8765)
    p.add_argument("--model", default=None, help="local HF model dir (default: bundled SmolLM2-135M-Instruct)")
    p.set_defaults(run=run)


def make_handler(backend, model_name: str):
    lock = threading.Lock()

    class Handler(BaseHTTPRequestHandler):
        def log_message(self, fmt, *args):  # quiet: one line per request on stderr
            sys.stderr.write(f"serve: {self.command} {self.path} {args[1] if len(args) > 1 else ''}\n")

        def _send(self, code: int, obj: dict) -> None:
            data = json.dumps(obj).encode()
            self.send_response(code)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

        def _error(self, code: int, msg: str) -> None:
            kind = "invalid_request_error" if code < 500 else "server_error"
            self._send(code, {"error": {"message": msg, "type": kind}})

        def do_GET(self):
            if self.path.rstrip("/") in ("/v1/models", "/models"):
                self._send(200, {"object": "list", "data": [{"id": model_name, "object": "model"}]})
            elif self.path.rstrip("/") in ("/health", ""):
                self._send(200, {"status": "ok"})
            else:
                self._error(404, f"no route {self.path}")

        def do_POST(self):
            if self.path.rstrip("/") not in ("/v1/chat/completions", "/chat/completions"):
                return self._error(404, f"no route {self.path}")
            length = int(self.headers.get("Content-Length") or 0)
            if length <= 0 or length > MAX_BODY:
                return self._error(400, "request body missing or too large")
            try:
                body = json.loads(self.rfile.read(length))
                messages = body["messages"]
                if not isinstance(messages, list) or not all(isinstance(m, dict) for m in messages):
                    raise TypeError("messages must be a list of {role, content}")
                max_tokens = int(body.get("max_tokens") or 256)
                temperature = float(body.get("temperature") or 0.0)
                grammar = body.get("grammar") or body.get("guided_grammar")
            except (ValueError, KeyError, TypeError) as err:
                return self._error(400, f"bad request: {err}")
            try:
                with lock:
                    text = backend.generate([messages], max_tokens, temperature=temperature, constraint=grammar)[0]
                    stats = backend.last_stats[-1] if getattr(backend, "last_stats", None) else None
            except (RuntimeError, ValueError) as err:
                return self._error(400 if grammar else 500, f"generation failed: {str(err).splitlines()[0]}")
            usage = {"prompt_tokens": stats.prompt_tokens, "completion_tokens": stats.new_tokens} if stats else {}
            self._send(200, {"id": f"chatcmpl-{time.time_ns()}", "object": "chat.completion",
                             "created": int(time.time()), "model": model_name, "usage": usage,
                             "choices": [{"index": 0, "finish_reason": "stop",
                                          "message": {"role": "assistant", "content": text}}]})

    return Handler


def run(args: argparse.Namespace) -> int:
    from graphthink.planner.backends import TransformersBackend

    backend = TransformersBackend(args.model)
    server = HTTPServer((args.host, args.port), make_handler(backend, backend.model_name))
    print(f"serving {backend.model_name} on http://{args.host}:{server.server_port}/v1", flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
    return 0
