"""`graphthink serve` under hostile clients: the real FastAPI app on a real uvicorn socket, over a stand-in
backend (so each case takes milliseconds), and one test with the bundled model for the early-stop bug."""

from __future__ import annotations

import contextlib
import json
import socket
import threading
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from dataclasses import dataclass

import pytest

from graphthink.server import ServeConfig, create_app


class Recorder:
    """A backend that answers "ok", records the size of every generation call and can be slow."""

    def __init__(self, delay: float = 0.05):
        self.delay, self.calls = delay, []

    def generate(self, prompts, max_new_tokens=256, *, temperature=0.0, constraint=None):
        if constraint is not None and "(" in constraint and ")" not in constraint:
            raise RuntimeError("[10:00:00] /project/cpp/grammar_parser.cc:42: EBNF parser error at line 1")
        self.calls.append(len(prompts))
        time.sleep(self.delay)
        return [f"ok {max_new_tokens}"] * len(prompts)


@dataclass
class Server:
    port: int
    backend: Recorder

    def post(self, body: bytes | dict, ctype: str = "application/json", timeout: float = 30) -> tuple[int, dict]:
        data = body if isinstance(body, bytes) else json.dumps(body).encode()
        req = urllib.request.Request(f"http://127.0.0.1:{self.port}/v1/chat/completions", data, {"Content-Type": ctype})
        try:
            with urllib.request.urlopen(req, timeout=timeout) as resp:
                return resp.status, json.loads(resp.read())
        except urllib.error.HTTPError as err:
            return err.code, json.loads(err.read())

    def get(self, path: str) -> tuple[int, dict]:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{self.port}{path}", timeout=10) as resp:
                return resp.status, json.loads(resp.read())
        except urllib.error.HTTPError as err:
            return err.code, json.loads(err.read())


@contextlib.contextmanager
def start(backend, config: ServeConfig) -> Iterator[Server]:
    import uvicorn

    sock = socket.create_server(("127.0.0.1", 0))
    server = uvicorn.Server(uvicorn.Config(create_app(backend, "stand-in", config), log_level="warning"))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not server.started and time.monotonic() < deadline:
        time.sleep(0.02)
    yield Server(sock.getsockname()[1], backend)
    server.should_exit = True
    thread.join(timeout=10)


@pytest.fixture(scope="module")
def srv() -> Iterator[Server]:
    with start(Recorder(), ServeConfig(body_timeout_s=1.0, max_body_bytes=20_000, batch_window_s=0.05)) as server:
        yield server


HI = [{"role": "user", "content": "hi"}]

BAD_REQUESTS = [
    ("content-not-string", {"messages": [{"role": "user", "content": 123}]}, 400, "messages.0.content"),
    ("messages-missing", {}, 400, "'messages' is required"),
    ("messages-empty", {"messages": []}, 400, "messages"),
    ("messages-not-list", {"messages": "hi"}, 400, "messages"),
    ("bad-role", {"messages": [{"role": "wizard", "content": "x"}]}, 400, "messages.0.role"),
    ("message-extra-field", {"messages": [{"role": "user", "content": "x", "name": 5}]}, 400, "unsupported field"),
    ("unknown-model", {"model": "gpt-9", "messages": HI}, 404, "model 'gpt-9' is not served here"),
    ("negative-max-tokens", {"messages": HI, "max_tokens": -5}, 400, "max_tokens"),
    ("huge-max-tokens", {"messages": HI, "max_tokens": 10**9}, 400, "max_tokens"),
    ("string-max-tokens", {"messages": HI, "max_tokens": "16"}, 400, "max_tokens"),
    ("temperature-too-high", {"messages": HI, "temperature": 9}, 400, "temperature"),
    ("stream-true", {"messages": HI, "stream": True}, 400, "stream"),
    ("n-two", {"messages": HI, "n": 2}, 400, "n"),
    ("unknown-field", {"messages": HI, "frobnicate": 1}, 400, "unsupported field 'frobnicate'"),
    ("two-grammars", {"messages": HI, "grammar": "a", "guided_grammar": "b"}, 400, "not both"),
    ("grammar-error", {"messages": HI, "grammar": 'root ::= ("a"'}, 400, "grammar cannot be used"),
]


@pytest.mark.parametrize("body,status,fragment", [c[1:] for c in BAD_REQUESTS], ids=[c[0] for c in BAD_REQUESTS])
def test_bad_request_is_answered_clearly(srv: Server, body, status, fragment):
    code, reply = srv.post(body)
    assert code == status, reply
    message = reply["error"]["message"]
    assert fragment in message and ".cc" not in message and "Traceback" not in message, message


@pytest.mark.parametrize("raw,ctype,status,fragment", [
    (b"not json", "application/json", 400, "JSON object"),
    (b"[1, 2]", "application/json", 400, "JSON object"),
    (b'{"messages": [{"role": "user", "content": "hi"}]}', "text/plain", 415, "Content-Type: application/json"),
    (b"x" * 30_000, "application/json", 413, "limit"),
], ids=["not-json", "json-list", "text-plain", "too-large"])
def test_bad_body_is_answered_clearly(srv: Server, raw, ctype, status, fragment):
    code, reply = srv.post(raw, ctype)
    assert code == status and fragment in reply["error"]["message"], reply


def test_routes(srv: Server):
    assert srv.get("/v1/models")[1]["data"][0]["id"] == "stand-in"
    assert srv.get("/health")[1]["status"] == "ok"
    code, reply = srv.get("/nowhere")
    assert code == 404 and "no route GET /nowhere" in reply["error"]["message"]


def test_a_valid_request_and_the_default_model_alias(srv: Server):
    code, reply = srv.post({"model": "default", "messages": HI, "max_tokens": 3})
    assert code == 200 and reply["choices"][0]["message"]["content"] == "ok 3"
    assert reply["choices"][0]["finish_reason"] in ("stop", "length")


def test_a_stalled_client_gets_408_and_blocks_nobody(srv: Server):
    with socket.create_connection(("127.0.0.1", srv.port)) as stalled:
        stalled.sendall(b"POST /v1/chat/completions HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                        b"Content-Length: 500\r\n\r\n{\"messages\": [")
        t0 = time.monotonic()
        code, _ = srv.post({"messages": HI, "max_tokens": 2})
        assert code == 200 and time.monotonic() - t0 < 1.0  # served while the other body is still missing
        stalled.settimeout(5)
        assert stalled.recv(200).startswith(b"HTTP/1.1 408")


def test_concurrent_requests_share_one_generation_call(srv: Server):
    srv.backend.calls.clear()
    results: list[int] = []
    threads = [threading.Thread(target=lambda: results.append(srv.post({"messages": HI, "max_tokens": 5})[0]))
               for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == [200] * 8
    assert max(srv.backend.calls) > 1 and sum(srv.backend.calls) == 8, srv.backend.calls


def test_a_request_that_waits_too_long_gets_504_and_the_server_stays_up():
    with start(Recorder(delay=1.5), ServeConfig(request_timeout_s=0.5)) as server:
        code, reply = server.post({"messages": HI})
        assert code == 504 and "did not finish within 0.5 s" in reply["error"]["message"]
        assert server.get("/health")[0] == 200


def test_a_full_queue_answers_503():
    codes: list[int] = []
    with start(Recorder(delay=0.5), ServeConfig(max_pending=1, max_batch=1, batch_window_s=0.001)) as server:

        def one() -> None:
            codes.append(server.post({"messages": HI})[0])

        threads = [threading.Thread(target=one) for _ in range(6)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert 503 in codes and 200 in codes, codes


@pytest.mark.slow
def test_real_model_answers_are_not_cut_to_one_token():
    """Issue 11: every answer not starting with <think> was cut to one token (the planner's early stop)."""
    from graphthink.planner.backends import TransformersBackend

    backend = TransformersBackend(contract_prefix=None)
    with start(backend, ServeConfig()) as server:
        code, reply = server.post({"messages": [{"role": "user", "content": "Name one fruit"}], "max_tokens": 16})
        assert code == 200, reply
        assert reply["usage"]["completion_tokens"] > 1, reply
