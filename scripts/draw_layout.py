"""Draw docs/layout.png: the pipeline grammar -> gtc -> gtdomain -> runtime, one box per package.

Run: python scripts/draw_layout.py (matplotlib, headless)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

OUT = Path(__file__).resolve().parents[1] / "docs" / "layout.png"

# name -> (x, y, width, height, title, body)
BOXES = {
    "grammar": (0.2, 6.0, 2.6, 1.6, "grammar/gt.lark", "the .gt syntax\n(lark, LALR)"),
    "domains": (0.2, 3.4, 2.6, 1.8, "domains/", "alfred.gt, virtualhome.gt, ...\ndata/ (class lists, PDDL)"),
    "compiler": (3.6, 4.4, 3.2, 3.2, "compiler/  (gtc)", "syntax -> semantic checks\n-> IR -> task graph\n"
                 "diagnostics\nbackends/: build writers"),
    "build": (3.6, 0.6, 3.2, 2.6, "build/<domain>/", "domain.json (IR), graph,\nprompts/*.j2, decoding/,\n"
              "reward_spec.json"),
    "gtdomain": (7.6, 4.4, 3.2, 3.2, "gtdomain/", "ir.py: the domain IR\nprompts.py  decoding.py\nrewards.py\n"
                 "(imports neither side)"),
    "runtime": (11.6, 1.6, 4.2, 6.0, "graphthink/  (runtime)", "domain.load_domain\n(.gt | build dir | IR JSON)\n"
                "simulate: one plan simulator\nplanner/  replanning/\ntraining/ (rewards)\neval/ (the one judge)\n"
                "envs/alfred  envs/virtualhome\ndatasets/  memory/  server/\ncommands/ (graphthink CLI)"),
}
# (from, to, label, optional start and end points where the facing sides' middles would cross a box)
ARROWS = [
    ("grammar", "compiler", "parses with", None),
    ("domains", "compiler", "compiles", None),
    ("compiler", "gtdomain", "builds the IR", None),
    ("compiler", "build", "gtc compile writes", None),
    ("gtdomain", "runtime", "prompts, grammars,\nreward spec", None),
    ("build", "runtime", "read as a domain", None),
    ("compiler", "runtime", "compile_file: a .gt on load", ((6.3, 4.4), (11.6, 3.4))),
]


def _anchor(box: tuple, toward: tuple) -> tuple[float, float]:
    """The middle of the side of `box` that faces the centre of `toward`."""
    x, y, w, h = box[:4]
    tx, ty = toward[0] + toward[2] / 2, toward[1] + toward[3] / 2
    cx, cy = x + w / 2, y + h / 2
    if abs(tx - cx) / w >= abs(ty - cy) / h:
        return (x + w, cy) if tx > cx else (x, cy)
    return (cx, y + h) if ty > cy else (cx, y)


def main() -> None:
    fig, ax = plt.subplots(figsize=(13, 6.4))
    for x, y, w, h, title, body in BOXES.values():
        ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.05", fc="#eef3fb", ec="#33507a"))
        ax.text(x + w / 2, y + h - 0.3, title, ha="center", va="top", fontsize=11, weight="bold")
        ax.text(x + w / 2, y + h - 0.8, body, ha="center", va="top", fontsize=10, linespacing=1.4)
    for src, dst, label, points in ARROWS:
        a, b = points or (_anchor(BOXES[src], BOXES[dst]), _anchor(BOXES[dst], BOXES[src]))
        ax.add_patch(FancyArrowPatch(a, b, arrowstyle="-|>", mutation_scale=14, color="#33507a", lw=1.3))
        ax.text((a[0] + b[0]) / 2, (a[1] + b[1]) / 2 + 0.12, label, ha="center", va="bottom", fontsize=9,
                color="#5a2d0c", bbox={"fc": "white", "ec": "none", "pad": 0.5})
    ax.set_xlim(0, 16)
    ax.set_ylim(0.2, 8)
    ax.axis("off")
    ax.set_title("GraphThink: grammar -> compiler -> compiled domain -> runtime", fontsize=13)
    fig.tight_layout()
    fig.savefig(OUT, dpi=110)
    print(OUT)


if __name__ == "__main__":
    main()
