"""Compile time of alfred.gt and of generated domains with 100, 1,000 and 5,000 subtasks (20 predicates each).

Measured, all in one run: the whole front end (`compiler.compile_file`: parse, checks, lowering, task graph),
the indexed edge construction alone (`compiler.taskgraph.build_edges`) and the naive all-pairs construction
(`build_edges_naive`) on the same subtasks. Prints a table, the growth per 10x subtasks and naive/indexed.

Generated domains: subtasks come in groups of GROUP over their own meta-class, so the number of truly
compatible pairs grows linearly (about GROUP successors per subtask), as in real domains where most pairs
of subtasks share no objects; the 20 predicates are shared by all groups.

    .venv/bin/python bench/compile.py [--sizes 100 1000 5000] [--naive-budget 60]
    .venv/bin/python bench/compile.py --hostile [--comment-mb 1 10 50] [--broken 2000 20000 80000]

`--hostile` times `compiler.check_file` (what `gtc check` runs) on files made to be slow: 1 / 10 / 50 MB of
comments after a small valid domain, and files of N broken declarations (every one a syntax error, so the
per-declaration error recovery runs N times). Linear = the time grows with the size, MB/s stays flat.
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import platform
import random
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from tqdm import tqdm

from compiler import compile_file
from compiler.taskgraph import build_edges, build_edges_naive, universe_of
from gtdomain.ir import Domain

REPO = Path(__file__).resolve().parents[1]
GROUP = 10
N_PREDICATES = 20


def generate(n_subtasks: int, n_predicates: int = N_PREDICATES, group: int = GROUP, seed: int = 0) -> str:
    """A valid .gt domain: n_subtasks subtasks over n_subtasks/group meta-classes and a shared `place`."""
    rng = random.Random(seed)
    n_groups = max(1, math.ceil(n_subtasks / group))
    lines = [f'domain generated_{n_subtasks} "generated: {n_subtasks} subtasks, {n_predicates} predicates"',
             "metaclass place = " + ", ".join(f"Place{i}" for i in range(8))]
    for g in range(n_groups):
        lines.append(f"metaclass c{g} = " + ", ".join(f"Item{g}x{i}" for i in range(4)))
    unary = [f"u{i}" for i in range(n_predicates - 4)]
    binary = [f"b{i}" for i in range(4)]
    lines += [f"predicate {p}(x)" for p in unary] + [f"predicate {p}(x, y)" for p in binary]
    lines.append("init " + ", ".join(f"not {p}(Item0x0)" for p in unary[:2]))
    for i in range(n_subtasks):
        g = i // group
        a, b, c = rng.sample(unary, 3)
        rel = rng.choice(binary)
        lines += [f'subtask S{i}(x: c{g}, y: place) "step {i} on the {{x}} at the {{y}}" {{',
                  f"  pre  {a}(x)" + (f", {rel}(x, y)" if rng.random() < 0.3 else ""),
                  f"  post {b}(x), not {a}(x)" + (f", {c}(x)" if rng.random() < 0.5 else "")
                  + (f", {rel}(x, y)" if rng.random() < 0.3 else ""),
                  "}"]
    return "\n".join(lines) + "\n"


HEAD = 'domain hostile "hostile input"\npredicate ready\ninit ready\n'
BROKEN = 'subtask Broken{i}( "never closed" {{\n  pre ready\n'


def comment_file(mb: float) -> str:
    line = "// a comment of forty characters, padding\n"
    return HEAD + line * int(mb * 2**20 / len(line))


def broken_file(n: int) -> str:
    return HEAD + "".join(BROKEN.format(i=i) for i in range(n))


def hostile(comment_mb: list[float], broken: list[int]) -> int:
    """Table of check_file times on the hostile files (one run each: the large ones take seconds)."""
    from compiler import check_file

    cases = [(f"comments {mb:g} MB", comment_file(mb)) for mb in comment_mb]
    cases += [(f"broken declarations {n:,}", broken_file(n)) for n in broken]
    print("| input | size (MB) | diagnostics | check wall (s) | check CPU (s) | MB per CPU s |")
    print("|---|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        check_file(REPO / "domains" / "alfred.gt")  # warm-up
        for label, text in cases:
            path = Path(tmp) / "hostile.gt"
            path.write_text(text, encoding="utf-8")
            del text
            wall, cpu, (_, diags, _) = best_of(lambda p=path: check_file(p), 1)
            mb = path.stat().st_size / 2**20
            print(f"| {label} | {mb:.2f} | {len(diags):,} | {wall:.2f} | {cpu:.2f} | {mb / max(cpu, 1e-9):.2f} |",
                  flush=True)
    return 0


def best_of(fn: Callable[[], object], repeat: int) -> tuple[float, float, object]:
    """Best wall-clock and best CPU seconds over `repeat` runs, and the result."""
    wall, cpu, result = math.inf, math.inf, None
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        result = fn()
        wall, cpu = min(wall, time.perf_counter() - w0), min(cpu, time.process_time() - c0)
    return wall, cpu, result


def edge_times(domain: Domain, naive_estimate: float, budget: float) -> tuple[float, float | None, bool]:
    """CPU seconds of the indexed and (unless estimated over budget) the naive construction; same edges?"""
    u = universe_of(domain)
    _, indexed_s, indexed = best_of(lambda: build_edges(u, domain.subtasks, domain.overrides), 3)
    if naive_estimate > budget:
        return indexed_s, None, True
    _, naive_s, naive = best_of(lambda: build_edges_naive(u, domain.subtasks, domain.overrides), 1)
    same = {(e.source, e.target) for e in indexed} == {(e.source, e.target) for e in naive}
    return indexed_s, naive_s, same


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 5000])
    ap.add_argument("--naive-budget", type=float, default=60.0, help="skip naive runs estimated above this (s)")
    ap.add_argument("--hostile", action="store_true", help="time gtc check on huge comment / broken files")
    ap.add_argument("--comment-mb", type=float, nargs="+", default=[1, 10, 50])
    ap.add_argument("--broken", type=int, nargs="+", default=[2000, 20000, 80000])
    args = ap.parse_args(argv)

    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, load average {os.getloadavg()[0]:.1f} at start", flush=True)
    if args.hostile:
        return hostile(args.comment_mb, args.broken)
    alfred = REPO / "domains" / "alfred.gt"
    rows, naive_per_pair = [], None
    with tempfile.TemporaryDirectory() as tmp:
        files = [("alfred.gt", alfred)]
        for n in args.sizes:
            path = Path(tmp) / f"generated_{n}.gt"
            path.write_text(generate(n), encoding="utf-8")
            files.append((f"generated {n:,}", path))
        compile_file(alfred)  # warm-up: grammar load, imports, caches
        compile_file(files[1][1] if len(files) > 1 else alfred)
        for label, path in tqdm(files, desc="timing", file=sys.stderr):
            repeat = 3 if path.stat().st_size < 200_000 else 2
            wall_s, cpu_s, domain = best_of(lambda p=path: compile_file(p), repeat)
            n = len(domain.subtasks)
            estimate = naive_per_pair * n * n if naive_per_pair else 0.0
            indexed_s, naive_s, same = edge_times(domain, estimate, args.naive_budget)
            if naive_s is not None:
                naive_per_pair = naive_s / (n * n)
            rows.append((label, n, len(domain.edges), wall_s, cpu_s, indexed_s, naive_s, same, estimate))

    print("\nCPU seconds (process time: robust on this shared machine); wall = elapsed, best of up to 3 runs.")
    print("| domain | subtasks | edges | compile wall (s) | compile CPU (s) | edges indexed CPU (s) "
          "| edges naive CPU (s) | naive / indexed |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for label, n, e, w, c, i, nv, same, est in rows:
        naive = f"{nv:.3f}" if nv is not None else f"skipped (est. {est:.0f} s > {args.naive_budget:.0f} s budget)"
        ratio = f"{nv / i:.1f}x" if nv is not None else "-"
        print(f"| {label} | {n:,} | {e:,} | {w:.3f} | {c:.3f} | {i:.3f} | {naive} | {ratio} |")
        assert same, f"{label}: indexed and naive edge sets differ"
    gen = [r for r in rows if r[0].startswith("generated")]
    print("\nGrowth of CPU time, scaled to a 10x increase in subtasks (linear = x10, quadratic = x100):")
    for a, b in itertools.pairwise(gen):
        k = math.log10(b[1] / a[1])
        print(f"  {a[1]:,} -> {b[1]:,}: compile x{(b[4] / a[4]) ** (1 / k):.1f}, "
              f"indexed edges x{(b[5] / a[5]) ** (1 / k):.1f}"
              + (f", naive edges x{(b[6] / a[6]) ** (1 / k):.1f}" if a[6] and b[6] else ""))
    thousand = next((r for r in gen if r[1] == 1000), None)
    if thousand:
        verdict = "meets" if thousand[4] < 2.0 else "misses"
        print(f"\nTarget: 1,000 subtasks compile in {thousand[4]:.2f} s CPU ({thousand[3]:.2f} s wall): "
              f"{verdict} the < 2 s target.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
