"""`gtc graph --png`: the task graph as a readable picture (node-link drawing + adjacency matrix)."""

from __future__ import annotations

import io
import math
from pathlib import Path

from compiler.atomic import write_file
from gtdomain.ir import Domain


def draw_png(domain: Domain, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch

    subs = domain.subtasks
    n = len(subs)
    if n > 60:
        raise ValueError(f"{n} subtasks are too many to draw readably (limit 60); use taskgraph.dot from gtc compile")
    pos = {s.name: (math.cos(2 * math.pi * i / n + math.pi / 2), math.sin(2 * math.pi * i / n + math.pi / 2))
           for i, s in enumerate(subs)}
    fig, (ax, mx) = plt.subplots(1, 2, figsize=(20, 10), gridspec_kw={"width_ratios": [1.15, 1]})
    for e in domain.edges:
        (x0, y0), (x1, y1) = pos[e.source], pos[e.target]
        if e.source == e.target:
            continue
        allow = e.origin == "allow"
        ax.add_patch(FancyArrowPatch((x0, y0), (x1, y1), arrowstyle="-|>", mutation_scale=12,
                                     connectionstyle="arc3,rad=0.12", shrinkA=22, shrinkB=22, lw=0.8,
                                     color="0.65" if allow else "tab:blue", linestyle="--" if allow else "-",
                                     alpha=0.6 if allow else 0.85))
    starts = set(domain.start_subtasks)
    for s in subs:
        x, y = pos[s.name]
        ax.text(x * 1.0, y * 1.0, f"[{s.label}] {s.name}", ha="center", va="center", fontsize=10,
                bbox={"boxstyle": "round,pad=0.4", "fc": "#fff4d6" if s.name in starts else "white",
                      "ec": "tab:orange" if s.name in starts else "0.3"})
        loops = [e for e in domain.edges if e.source == e.target == s.name]
        if loops:
            ax.text(x * 1.17, y * 1.17, "↻", ha="center", va="center", fontsize=14, color="tab:blue")
    ax.set_xlim(-1.45, 1.45)
    ax.set_ylim(-1.3, 1.3)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(f"Task graph of '{domain.name}': {n} subtasks, {len(domain.edges)} edges\n"
                 "blue: transition compatibility, grey dashed: allow override, orange: start nodes, ↻ self-loop",
                 fontsize=11)
    index = {s.name: i for i, s in enumerate(subs)}
    grid = [[0.0] * n for _ in range(n)]
    for e in domain.edges:
        grid[index[e.source]][index[e.target]] = 1.0 if e.origin == "compatibility" else 0.5
    mx.imshow(grid, cmap="Blues", vmin=0, vmax=1)
    labels = [f"[{s.label}] {s.signature()}" for s in subs]
    mx.set_xticks(range(n), [s.label for s in subs], fontsize=9)
    mx.set_yticks(range(n), labels, fontsize=9)
    mx.set_xlabel("next subtask (q)")
    mx.set_ylabel("previous subtask (p)")
    mx.set_title("Adjacency: p → q (dark: compatibility, light: allow)", fontsize=11)
    mx.set_xticks([i - 0.5 for i in range(1, n)], minor=True)
    mx.set_yticks([i - 0.5 for i in range(1, n)], minor=True)
    mx.grid(which="minor", color="0.85", lw=0.5)
    mx.tick_params(which="minor", length=0)
    fig.tight_layout()
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=110)
    finally:
        plt.close(fig)
    write_file(out, buf.getvalue())
