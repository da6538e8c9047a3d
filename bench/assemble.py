"""Assemble BENCHMARKS.md from the per-area results in bench/results/ (each written by its benchmark).

Usage: python bench/assemble.py   (rewrites BENCHMARKS.md in the repository root)
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ORDER = [
    ("compile.md", "Compiler (issue 2): bench/compile.py"),
    ("hostile_check.md", "gtc check on hostile input (issue 11): bench/compile.py --hostile"),
    ("world.md", "ALFRED world and executor (issue 3): bench/world.py"),
    ("eval.md", "Datasets, oracle and task-graph search baseline (issues 3, 10): graphthink eval"),
    ("pddl_crosscheck.md", "PDDL cross-check, ALFRED's planner's plans in the domain (issue 10): "
                           "bench/pddl_crosscheck.py"),
    ("trained_planner.md", "The trained planner (issue 12): full sets, ablations, GRPO, decoding speed"),
    ("planner.md", "Untrained planner (issue 4): strategies x decoding x verification"),
    ("rewards.md", "Rewards (issue 5): bench/rewards.py"),
    ("grpo.md", "GRPO training on this CPU (issue 5): graphthink train"),
    ("replan.md", "Scene graph and event-driven replanning (issue 6): bench/replan.py"),
    ("virtualhome.md", "VirtualHome (issue 7)"),
    ("virtualhome_trained.md", "VirtualHome: the planner's input from the scene, the 105 test tasks (issue 14)"),
    ("serve.md", "graphthink serve under load (issue 11): bench/serve.py"),
]

HEADER = """# Benchmarks

Every number below was measured on this project's development machine: x86_64, **2 CPU cores shared with
other jobs**, no GPU (no device was lent in the session that produced them), Python 3.11, torch 2.13 CPU.
Ratios are measured side by side in one run; absolute seconds are inflated by CPU contention and should be
compared only within a table. Each section names the command that produced it; the sections are the files in
`bench/results/`, assembled by `python bench/assemble.py`.

"""


def main() -> None:
    parts = [HEADER]
    for name, title in ORDER:
        path = ROOT / "bench" / "results" / name
        if not path.is_file():
            continue
        body = path.read_text(encoding="utf-8").strip().splitlines()
        if body and body[0].startswith("# "):
            body = body[1:]
        body = [("#" + line) if line.startswith("#") else line for line in body]
        parts.append(f"## {title}\n\n(from `bench/results/{name}`)\n" + "\n".join(body).strip() + "\n")
    text = "\n".join(parts)
    (ROOT / "BENCHMARKS.md").write_text(text, encoding="utf-8")
    print(f"wrote BENCHMARKS.md ({len(text.splitlines())} lines)")


if __name__ == "__main__":
    main()
