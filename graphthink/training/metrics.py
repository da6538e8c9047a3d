"""Training metrics: a JSONL log of every TRL log event and a PNG of the reward curve per component."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path
from typing import Any

from transformers import TrainerCallback

COMPONENT_KEYS = ("rewards/r_fmt/mean", "rewards/r_node/mean", "rewards/r_edge/mean", "rewards/r_inst/mean",
                  "rewards/r_sim/mean")


class MetricsLog(TrainerCallback):
    """Appends {"step", "epoch", ...TRL's logged metrics} to metrics.jsonl on every log event (main process)."""

    def __init__(self, path: str | Path):
        self.path = Path(path)

    def on_log(self, args, state, control, logs: dict[str, Any] | None = None, **kwargs):
        if not state.is_world_process_zero or not logs:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        row = {"step": state.global_step, "epoch": state.epoch, **logs}
        with self.path.open("a", encoding="utf-8") as fh:
            fh.write(json.dumps(row, default=float) + "\n")


class StopFile(TrainerCallback):
    """Ends training gracefully after the current step when `path` exists (`touch OUTPUT/STOP`): the Trainer
    then saves its checkpoint and `graphthink train` writes the model and the plot as at the end of a run."""

    def __init__(self, path: str | Path):
        self.path = Path(path)

    def on_step_end(self, args, state, control, **kwargs):
        if self.path.exists():
            control.should_training_stop = True
            control.should_save = True
        return control


class StopAt(TrainerCallback):
    """Ends training after step `step` (the schedule stays that of max_steps): reproduces a run that was
    stopped early with the STOP file."""

    def __init__(self, step: int | None):
        self.step = step

    def on_step_end(self, args, state, control, **kwargs):
        if self.step is not None and state.global_step >= self.step:
            control.should_training_stop = True
            control.should_save = True
        return control


def read_metrics(path: str | Path) -> list[dict[str, Any]]:
    """The training rows of a metrics log (those with a reward), last entry per step (a resume re-logs)."""
    by_step: dict[int, dict[str, Any]] = {}
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        if line.strip():
            row = json.loads(line)
            if "reward" in row:
                by_step[row["step"]] = row
    return [by_step[s] for s in sorted(by_step)]


def plot_loss(metrics_path: str | Path, png_path: str | Path, title: str = "SFT loss") -> str | None:
    """Plot the training loss against the step (SFT runs); None when no loss was logged."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [json.loads(x) for x in Path(metrics_path).read_text(encoding="utf-8").splitlines() if x.strip()]
    rows = [r for r in rows if "loss" in r and "step" in r]
    if not rows:
        return None
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot([r["step"] for r in rows], [r["loss"] for r in rows], color="k", lw=1.5)
    ax.set(xlabel="step", ylabel="loss (completion tokens)", yscale="log")
    ax.set_title("\n".join(textwrap.wrap(title, 60)), fontsize=10)  # dataset paths make long titles
    fig.tight_layout()
    return _save_png(fig, png_path)


def _save_png(fig, png_path: str | Path) -> str:
    """Render the figure and write it atomically with the usual file mode (compiler.atomic)."""
    import io

    import matplotlib.pyplot as plt

    from compiler.atomic import write_file

    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=110)
    finally:
        plt.close(fig)
    return str(write_file(png_path, buf.getvalue()))


def _smooth(values: list[float], k: int) -> list[float]:
    out, acc = [], []
    for v in values:
        acc.append(v)
        acc = acc[-k:]
        out.append(sum(acc) / len(acc))
    return out


def plot_rewards(metrics_path: str | Path, png_path: str | Path, title: str = "GRPO reward curve",
                 smooth: int = 5) -> str:
    """Plot R_total and each component (raw, and a moving average) against the step; write the PNG atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = read_metrics(metrics_path)
    if not rows:
        raise ValueError(f"{metrics_path}: no reward metrics logged yet")
    steps = [r["step"] for r in rows]
    fig, (ax_total, ax_comp) = plt.subplots(1, 2, figsize=(12, 4.2))
    total = [r["reward"] for r in rows]
    ax_total.plot(steps, total, color="0.75", lw=1, label="R_total (per step)")
    ax_total.plot(steps, _smooth(total, smooth), color="k", lw=2, label=f"R_total (mean of {smooth})")
    top = sum(any(key in r for r in rows) for key in COMPONENT_KEYS)
    ax_total.set(xlabel="step", ylabel=f"reward (max {top or 4})", title="R_total")
    ax_total.legend(loc="best", fontsize=8)
    for key in COMPONENT_KEYS:
        if any(key in r for r in rows):
            vals = [r.get(key, float("nan")) for r in rows]
            line, = ax_comp.plot(steps, _smooth(vals, smooth), lw=2, label=key.split("/")[1])
            ax_comp.plot(steps, vals, lw=0.8, alpha=0.35, color=line.get_color())
    ax_comp.set(xlabel="step", ylabel="reward (max 1)", title=f"components (mean of {smooth})", ylim=(-0.05, 1.05))
    ax_comp.legend(loc="best", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return _save_png(fig, png_path)
