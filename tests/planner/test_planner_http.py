"""The OpenAI-compatible HTTP backend: retries, timeouts, a clear error when down, and a real local server."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import ClassVar

import pytest

from graphthink.planner import BackendError, OpenAIBackend, Planner, is_local, make_backend

ENV = {"obj": ["Apple", "Knife"], "rec": ["CounterTop", "Microwave"], "mov": ["Bowl"], "spec": ["Microwave"]}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_make_backend_gives_threads_and_dtype_to_the_local_model_only():
    server = make_backend("http://127.0.0.1:1/v1", "m", threads=2, dtype="float32")
    assert isinstance(server, OpenAIBackend) and server.model == "m" and not is_local("http://127.0.0.1:1/v1")
    assert is_local(None) and is_local("transformers")
    with pytest.raises(ValueError, match="unknown backend 'ollama'"):
        make_backend("ollama", threads=2)


def test_server_down_is_one_clear_line():
    backend = OpenAIBackend(f"http://127.0.0.1:{free_port()}/v1", retries=2, backoff=0.01, timeout=2)
    with pytest.raises(BackendError) as info:
        backend.generate(["hi"])
    msg = str(info.value)
    assert "\n" not in msg and "cannot reach the model server" in msg and "2 attempt" in msg


class Flaky(BaseHTTPRequestHandler):
    calls: ClassVar[list] = []
    plan: ClassVar[dict] = {"fail": 2, "sleep": 0.0}

    def log_message(self, *args):
        pass

    def do_POST(self):
        body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
        Flaky.calls.append(body)
        time.sleep(Flaky.plan["sleep"])
        if len(Flaky.calls) <= Flaky.plan["fail"]:
            self.send_response(503)
            self.end_headers()
            self.wfile.write(b"busy")
            return
        data = json.dumps({"choices": [{"message": {"role": "assistant", "content": "ok"}}]}).encode()
        self.send_response(200)
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)


@pytest.fixture
def flaky():
    Flaky.calls.clear()
    server = ThreadingHTTPServer(("127.0.0.1", 0), Flaky)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_port}/v1"
    server.shutdown()
    server.server_close()


def test_retries_with_backoff_then_succeeds(flaky):
    Flaky.plan.update(fail=2, sleep=0.0)
    out = OpenAIBackend(flaky, retries=3, backoff=0.01).generate(["hi"], 8, constraint="root ::= \"ok\"")
    assert out == ["ok"] and len(Flaky.calls) == 3 and Flaky.calls[-1]["grammar"] == 'root ::= "ok"'


def test_gives_up_after_retries_and_on_timeout(flaky):
    Flaky.plan.update(fail=10, sleep=0.0)
    with pytest.raises(BackendError, match="HTTP 503"):
        OpenAIBackend(flaky, retries=2, backoff=0.01).generate(["hi"])
    Flaky.calls.clear()
    Flaky.plan.update(fail=0, sleep=1.0)
    with pytest.raises(BackendError, match="no answer within"):
        OpenAIBackend(flaky, retries=1, timeout=0.2).generate(["hi"])


@pytest.mark.slow
def test_real_graphthink_serve_process_constrained_plan(alfred_domain):
    port = free_port()
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "TOKENIZERS_PARALLELISM": "false"}
    proc = subprocess.Popen([sys.executable, "-m", "graphthink.cli", "serve", "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=env)
    try:
        line = proc.stdout.readline()
        assert "serving" in line, line
        backend = OpenAIBackend(f"http://127.0.0.1:{port}/v1", timeout=300, retries=1)
        planner = Planner(alfred_domain, backend, constrained=True, max_iterations=1, max_new_tokens=64)
        result = planner.plan("Put a hot apple on the counter.", ENV)
        assert result.first.verification.graph_ok, result.raw
    finally:
        proc.terminate()
        proc.wait(timeout=30)
