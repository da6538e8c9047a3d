"""The evaluation reports, both from the one judge's summary (graphthink.eval.judge.summarize): ALFRED's
results.json, report.md and the horizon figure (paper Fig. "varying horizons"); VirtualHome's results.json,
summary.md and errors.png (EAI's figures in %)."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path

from compiler.atomic import publish_dir
from graphthink.eval.judge import Judgement, group, summarize

COLUMNS = (("accuracy", "Acc"), ("sr", "SR"), ("gc", "GC"), ("gpr", "GPR"), ("msr", "MSR"), ("asr", "ASR"),
           ("wtr", "WTR"), ("aer", "AER"))


def results(runs: Mapping[str, Sequence[Judgement]], meta: Mapping[str, object]) -> dict:
    out: dict = {"meta": dict(meta), "planners": {}}
    for name, items in runs.items():
        out["planners"][name] = {
            "summary": summarize(items),
            "by_horizon": {str(h): summarize(js) for h, js in group(items, lambda j: j.horizon).items()},
            "by_task_type": {str(t): summarize(js) for t, js in group(items, lambda j: j.task_type).items()},
            "tasks": [j.to_json() for j in items],
        }
    return out


def _pct(x: float) -> str:
    return f"{100 * x:.2f}"


def _table(rows: Sequence[tuple[str, Mapping[str, float]]], first: str) -> list[str]:
    head = f"| {first} | n | " + " | ".join(label for _, label in COLUMNS) + " | s/plan |"
    lines = [head, "|" + "---|" * (len(COLUMNS) + 3)]
    for key, s in rows:
        lines.append(f"| {key} | {int(s['tasks'])} | " + " | ".join(_pct(s[k]) for k, _ in COLUMNS)
                     + f" | {s['seconds']:.4f} |")
    return lines


def markdown(res: Mapping) -> str:
    meta = res["meta"]
    lines = [f"# Evaluation: {meta.get('dataset', '')}", "",
             f"Domain `{meta.get('domain', '')}`, {meta.get('tasks', 0)} tasks. Rates in %, time in seconds per plan.",
             "Acc: planner success (graph verification, then GT match, else execution in the world); SR/GC: "
             "ALFRED's success and goal-condition rates of executing the plan; GPR: graph pass rate; MSR/ASR/WTR/"
             "AER: missing, additional, wrong-transfer and affordance error rates (docs/eval.md).", ""]
    lines += ["## Overall", ""]
    lines += [*_table([(n, p["summary"]) for n, p in res["planners"].items()], "planner"), ""]
    for name, p in res["planners"].items():
        lines += [f"## {name}: by horizon", ""]
        lines += [*_table([(h, s) for h, s in p["by_horizon"].items()], "subtasks"), ""]
        lines += [f"## {name}: by task type", ""]
        lines += [*_table([(t, s) for t, s in p["by_task_type"].items()], "task type"), ""]
    if "ablations" in res:
        lines += _ablation_table(res["ablations"])
    lines += ["![horizon figure](horizon.png)", ""]
    return "\n".join(lines)


def _ablation_table(ab: Mapping) -> list[str]:
    lines = ["## Closed-loop ablations", "",
             f"Each planner's plan run through the closed loop (replanner: {ab['replanner']}). SR/GC in %; replans "
             "and low-level steps are means per task.", "",
             "| planner | ablation | n | SR | GC | replans | steps |", "|---|---|---|---|---|---|---|"]
    for planner, by_ab in ab["planners"].items():
        for name, a in by_ab.items():
            s = a["summary"]
            lines.append(f"| {planner} | {name} | {int(s['n'])} | {_pct(s['sr'])} | {_pct(s['gc'])} | "
                         f"{s['replans']:.2f} | {s['steps']:.1f} |")
    return [*lines, ""]


def horizon_figure(res: Mapping, path: Path) -> None:
    """Four panels like the paper's: (a) accuracy, (b) GPR, (c) time, (d) MSR/ASR/WTR/AER vs horizon."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(18, 4))
    styles = ("-", "--", ":", "-.")
    for k, (name, p) in enumerate(res["planners"].items()):
        hs = sorted(p["by_horizon"], key=int)
        x = [int(h) for h in hs]

        def get(key: str, p: Mapping = p, hs: list[str] = hs) -> list[float]:
            return [p["by_horizon"][h][key] for h in hs]

        axes[0].plot(x, [100 * v for v in get("accuracy")], "o-", label=name)
        axes[1].plot(x, [100 * v for v in get("gpr")], "o-", label=name)
        axes[2].plot(x, get("seconds"), "o-", label=name)
        for key, color in zip(("msr", "asr", "wtr", "aer"), ("C0", "C1", "C2", "C3"), strict=True):
            axes[3].plot(x, [100 * v for v in get(key)], linestyle=styles[k % 4], marker="o", color=color,
                         label=f"{key.upper()} {name}")
    titles = ("(a) Accuracy (%)", "(b) Graph pass rate (%)", "(c) Inference time (s/plan)", "(d) Error rates (%)")
    for ax, title in zip(axes, titles, strict=True):
        ax.set_title(title)
        ax.set_xlabel("subtasks (horizon)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylim(-2, 102)
    axes[1].set_ylim(-2, 102)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


REPORT_FILES = frozenset({"results.json", "report.md", "horizon.png"})


def is_report_dir(path: Path) -> bool:
    """A directory `write_report` made: results.json and nothing but the report's files."""
    names = {p.name for p in Path(path).iterdir()}
    return "results.json" in names and names <= REPORT_FILES


def write_report(out_dir: str | Path, res: Mapping) -> Path:
    """Write results.json, report.md and horizon.png into a temporary folder, then move it into place. An
    existing `out_dir` is replaced only if it is an earlier report (compiler.atomic.publish_dir)."""
    out = Path(out_dir)

    def fill(tmp: Path) -> None:
        (tmp / "results.json").write_text(json.dumps(res, indent=1), encoding="utf-8")
        (tmp / "report.md").write_text(markdown(res), encoding="utf-8")
        horizon_figure(res, tmp / "horizon.png")

    publish_dir(out, fill, is_report_dir, what="an eval report")
    return out


def vh_error_categories() -> tuple[str, ...]:
    from graphthink.envs.virtualhome.runner import ERROR_CATEGORIES

    return (*ERROR_CATEGORIES, "unsupported", "other")


def virtualhome_summary(items: Sequence[Judgement]) -> dict:
    """The VirtualHome report's figures from the one summary, in % of tasks: success (instance-level goal, as
    EAI), class-level success, executability, error categories, per family; plan latency in seconds."""
    s = summarize(items)

    def pct(rate: float) -> float:
        return round(100.0 * rate, 1)

    return {"tasks": s["tasks"], "success": pct(s["accuracy"]), "class_success": pct(s["class_success"]),
            "executable": pct(s["executable"]),
            "latency_s": {k: round(v, 3) for k, v in s["latency_s"].items()},
            "errors": {c: pct(s["errors"].get(c, 0.0)) for c in vh_error_categories()},
            "by_family": {str(f): pct(summarize(js)["accuracy"])
                          for f, js in sorted(group(items, lambda j: j.task_type).items())}}


def virtualhome_table(summaries: Mapping[str, Mapping]) -> str:
    """One row per variant of `virtualhome_summary`s: success, class-level success, executability, error
    categories (% of tasks), plan latency."""
    cats = vh_error_categories()
    head = ("| variant | tasks | success % | class-level success % | executable % | " + " | ".join(cats)
            + " | plan s median | plan s p90 |\n")
    head += "|" + "---|" * (7 + len(cats)) + "\n"
    rows = "".join(f"| {k} | {s['tasks']} | {s['success']} | {s['class_success']} | {s['executable']} | "
                   + " | ".join(str(s["errors"][c]) for c in cats)
                   + f" | {s['latency_s']['median']} | {s['latency_s']['p90']} |\n" for k, s in summaries.items())
    return head + rows


VH_REPORT_FILES = frozenset({"results.json", "summary.md", "errors.png"})


def is_vh_report(path: Path) -> bool:
    names = {p.name for p in Path(path).iterdir()}
    return "results.json" in names and names <= VH_REPORT_FILES


def write_virtualhome_report(out: Path, results: Mapping[str, Sequence[Judgement]]) -> list[Path]:
    """results.json (per variant: summary + judgements), summary.md and errors.png, as one directory moved
    into place; an existing `out` is replaced only if it is an earlier such report (compiler.atomic)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    summaries = {k: virtualhome_summary(v) for k, v in results.items()}
    payload = {k: {"summary": summaries[k], "judgements": [j.to_json() for j in v]} for k, v in results.items()}

    def fill(tmp: Path) -> None:
        (tmp / "results.json").write_text(json.dumps(payload, indent=1), encoding="utf-8")
        (tmp / "summary.md").write_text(virtualhome_table(summaries), encoding="utf-8")
        cats = vh_error_categories()
        fig, ax = plt.subplots(figsize=(9, 3.5))
        width = 0.8 / max(1, len(summaries))
        for i, (name, s) in enumerate(summaries.items()):
            ax.bar([x + i * width for x in range(len(cats) + 2)], [s["success"], s["executable"]]
                   + [s["errors"][c] for c in cats], width, label=name)
        ax.set_xticks([x + width * (len(summaries) - 1) / 2 for x in range(len(cats) + 2)])
        ax.set_xticklabels(["success", "executable", *cats], rotation=30, ha="right", fontsize=8)
        ax.set_ylabel("% of tasks")
        ax.legend(fontsize=8)
        fig.tight_layout()
        try:
            fig.savefig(tmp / "errors.png", format="png", dpi=120)
        finally:
            plt.close(fig)

    publish_dir(Path(out), fill, is_vh_report, what="a VirtualHome report")
    return [Path(out) / n for n in ("results.json", "summary.md", "errors.png")]
