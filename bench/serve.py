"""Bounded load test of `graphthink serve` on loopback: N requests from C concurrent clients, one stalled client.

Starts `graphthink serve --port 0` (the bundled SmolLM2-135M) as a subprocess, sends one warm-up request, then
runs C client threads that share N chat-completion requests (different short prompts, max_tokens M, greedy)
while one more client keeps a connection open with half a request body (the server must answer it 408 after
--body-timeout and keep serving everyone else; it reconnects and stalls again for the whole run). Reports
p50 / p90 / p99 / max latency, failures (any status other than 200, or a transport error), throughput, the
generation calls the server made (from /health: batching) and whether the server still answers afterwards.

    PYTHONPATH=. .venv/bin/python bench/serve.py [--requests 200] [--clients 16] [--max-tokens 8] [--max-batch 8]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import socket
import statistics
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from dataclasses import dataclass


@dataclass(frozen=True)
class Result:
    status: int
    seconds: float
    completion_tokens: int


def post(port: int, body: dict, timeout: float = 300.0) -> Result:
    req = urllib.request.Request(f"http://127.0.0.1:{port}/v1/chat/completions", json.dumps(body).encode(),
                                 {"Content-Type": "application/json"})
    t0 = time.perf_counter()
    try:
        with urllib.request.urlopen(req, timeout=timeout) as resp:
            data = json.loads(resp.read())
            return Result(resp.status, time.perf_counter() - t0, data["usage"]["completion_tokens"])
    except urllib.error.HTTPError as err:
        return Result(err.code, time.perf_counter() - t0, 0)
    except (OSError, ValueError):
        return Result(-1, time.perf_counter() - t0, 0)


def get(port: int, path: str) -> dict:
    with urllib.request.urlopen(f"http://127.0.0.1:{port}{path}", timeout=30) as resp:
        return json.loads(resp.read())


def stalled_client(port: int, stop: threading.Event, answers: list[bytes]) -> None:
    """Send headers and half a body, then nothing; read what the server answers; repeat until stopped."""
    while not stop.is_set():
        with socket.create_connection(("127.0.0.1", port)) as s:
            s.sendall(b"POST /v1/chat/completions HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                      b"Content-Length: 400\r\n\r\n{\"messages\": [")
            s.settimeout(1.0)
            while not stop.is_set():
                try:
                    data = s.recv(4096)
                except TimeoutError:
                    continue
                if data:
                    answers.append(data.split(b"\r\n", 1)[0])
                break


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, max(0, round(q / 100 * (len(ordered) - 1))))]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--requests", type=int, default=200)
    ap.add_argument("--clients", type=int, default=16)
    ap.add_argument("--max-tokens", type=int, default=8)
    ap.add_argument("--max-batch", type=int, default=8)
    ap.add_argument("--body-timeout", type=float, default=5.0)
    args = ap.parse_args(argv)

    env = {**os.environ, "HF_HUB_OFFLINE": "1", "TOKENIZERS_PARALLELISM": "false"}
    cmd = [sys.executable, "-m", "graphthink.cli", "serve", "--port", "0", "--max-batch", str(args.max_batch),
           "--body-timeout", str(args.body_timeout)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = proc.stdout.readline()
        if "serving" not in line:
            print(f"server did not start: {line!r} {proc.stderr.read()[-500:]}", file=sys.stderr)
            return 1
        port = int(line.rsplit(":", 1)[1].split("/")[0])
        print(f"machine: {platform.machine()}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at "
              f"start; server: {' '.join(cmd[2:])}", flush=True)
        warm = post(port, {"messages": [{"role": "user", "content": "Say hi."}], "max_tokens": args.max_tokens})
        assert warm.status == 200, warm

        results: list[Result] = []
        lock, counter = threading.Lock(), iter(range(args.requests))

        def client() -> None:
            while True:
                with lock:
                    i = next(counter, None)
                if i is None:
                    return
                body = {"messages": [{"role": "user", "content": f"Name fruit number {i}."}],
                        "max_tokens": args.max_tokens, "temperature": 0}
                r = post(port, body)
                with lock:
                    results.append(r)

        stop, stalled_answers = threading.Event(), []
        staller = threading.Thread(target=stalled_client, args=(port, stop, stalled_answers), daemon=True)
        staller.start()
        time.sleep(0.2)
        t0 = time.perf_counter()
        threads = [threading.Thread(target=client) for _ in range(args.clients)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        wall = time.perf_counter() - t0
        stop.set()
        staller.join(timeout=5)
        health = get(port, "/health")
        after = post(port, {"messages": [{"role": "user", "content": "Still there?"}], "max_tokens": 4})
        lat = [r.seconds for r in results if r.status == 200]
        failed = [r.status for r in results if r.status != 200]
        print(f"\n{args.requests} requests, {args.clients} concurrent clients + 1 stalled client, max_tokens "
              f"{args.max_tokens}, --max-batch {args.max_batch}, --body-timeout {args.body_timeout:g} s")
        print("| requests | ok | failed | p50 (s) | p90 (s) | p99 (s) | max (s) | wall (s) | requests/s "
              "| generation calls | largest batch | stalled client answered | server up after |")
        print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|")
        stalled = ", ".join(sorted({a.decode("latin-1") for a in stalled_answers})) or "not yet"
        print(f"| {len(results)} | {len(lat)} | {len(failed)} | {statistics.median(lat):.2f} | "
              f"{percentile(lat, 90):.2f} | {percentile(lat, 99):.2f} | {max(lat):.2f} | {wall:.1f} | "
              f"{len(lat) / wall:.2f} | {health['batches']} | {health['largest_batch']} | "
              f"{len(stalled_answers)}x {stalled} | {'yes' if after.status == 200 else 'NO'} |")
        print(f"completion tokens per answer: mean {statistics.mean(r.completion_tokens for r in results):.1f}")
        ok = not failed and after.status == 200 and proc.poll() is None
        return 0 if ok else 1
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()


if __name__ == "__main__":
    sys.exit(main())
