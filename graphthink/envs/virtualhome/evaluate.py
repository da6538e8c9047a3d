"""Evaluate plans on VirtualHome tasks in the simulator: success, executability, error categories, plots.

    python -m graphthink.envs.virtualhome gt                  # GT programs and GT plans in the simulator
    python -m graphthink.envs.virtualhome eval --domain domains/virtualhome.gt --n 26 --out out/vh
"""

from __future__ import annotations

import json
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

from tqdm import tqdm

from graphthink.datasets.virtualhome import VHTask
from graphthink.envs.virtualhome.env import VirtualHomeEnv
from graphthink.envs.virtualhome.runner import ERROR_CATEGORIES, run_plan
from graphthink.envs.virtualhome.scene import scene_objects, scene_view
from graphthink.plan import Step
from gtdomain.ir import Domain

# task -> (steps, "" or "category: message" when no plan could be made, e.g. "parsing: ...", "unsupported: ...")
PlanFn = Callable[[VHTask], tuple[list[Step], str]]


@dataclass(frozen=True)
class Judgement:
    task: str
    family: str
    plan: tuple[str, ...]
    success: bool
    executable: bool
    error: str
    message: str
    unmet: tuple[str, ...]
    script: tuple[str, ...]
    seconds: float = 0.0
    additional_steps: int = 0  # lines whose effect already held (EAI: additional step; execution goes on)
    class_success: bool = False  # the goal holds for some one-to-one choice of same-class instances


def run_program(task: VHTask) -> Judgement:
    """The task's GT program, line by line in the simulator, then its goal. As for plans, an additional step
    (its effect already holds) is reported but execution goes on; any other error stops it."""
    env = VirtualHomeEnv(task.init_graph())
    failure, additional = None, []
    for line in task.program:
        res = env.step(line)
        if res.ok:
            continue
        if res.category != "additional_step":
            failure = res
            break
        additional.append(res)
    unmet = tuple(task.goal_spec().unmet(env.graph(), env.executed()))
    shown = failure or (additional[0] if additional else None)
    by_class = failure is None and not task.goal_spec().unmet(env.graph(), env.executed(), by_class=True)
    return Judgement(task.id, task.family, task.program, failure is None and not unmet, failure is None,
                     failure.category if failure else "", shown.message if shown else "", unmet, env.executed(),
                     additional_steps=len(additional), class_success=by_class)


def judge(domain: Domain, task: VHTask, steps: Sequence[Step], parse_error: str = "",
          seconds: float = 0.0) -> Judgement:
    plan = tuple(s.text() for s in steps)
    if parse_error and not steps:
        category, _, message = parse_error.partition(": ")
        return Judgement(task.id, task.family, plan, False, False, category, message, (), (), seconds)
    r = run_plan(domain, steps, task.init_graph(), task.goal_spec())
    return Judgement(task.id, task.family, plan, r.success, r.executable, r.error, r.message, r.unmet, r.script,
                     seconds, r.additional_steps, r.class_success)


def evaluate(domain: Domain, tasks: Sequence[VHTask], plan_fn: PlanFn, name: str = "plans",
             progress: bool = True) -> list[Judgement]:
    out = []
    for task in tqdm(tasks, desc=f"virtualhome {name}", unit="task", disable=not progress):
        t0 = time.perf_counter()
        steps, err = plan_fn(task)
        out.append(judge(domain, task, steps, err, time.perf_counter() - t0))
    return out


def gt_plans(task: VHTask) -> tuple[list[Step], str]:
    return task.plan_steps(), ""


def summarize(judgements: Sequence[Judgement]) -> dict:
    n = len(judgements)
    errors = Counter(j.error for j in judgements if j.error)
    errors["additional_step"] += sum(1 for j in judgements if j.additional_steps and not j.error)
    pct = (lambda k: round(100.0 * k / n, 1)) if n else (lambda k: 0.0)
    seconds = sorted(j.seconds for j in judgements)
    return {"tasks": n, "success": pct(sum(j.success for j in judgements)),
            "class_success": pct(sum(j.class_success for j in judgements)),
            "executable": pct(sum(j.executable for j in judgements)),
            "latency_s": {"median": round(_quantile(seconds, 0.5), 3), "p90": round(_quantile(seconds, 0.9), 3)},
            "errors": {c: pct(errors.get(c, 0)) for c in (*ERROR_CATEGORIES, "unsupported", "other")},
            "by_family": {f: round(100.0 * sum(j.success for j in judgements if j.family == f)
                                   / sum(1 for j in judgements if j.family == f), 1)
                          for f in sorted({j.family for j in judgements})}}


def _quantile(values: Sequence[float], q: float) -> float:
    """Linear-interpolation quantile of sorted `values` (0 for none)."""
    if not values:
        return 0.0
    pos = q * (len(values) - 1)
    lo = int(pos)
    hi = min(lo + 1, len(values) - 1)
    return values[lo] + (values[hi] - values[lo]) * (pos - lo)


def planner_view(domain: Domain, task: VHTask) -> tuple[dict[str, list[str]], tuple[tuple[str, ...], ...]]:
    """(env_objects, initial atoms) the planner gets for a task in `domain`'s names: what a user has before
    planning — the scene (`scene.scene_objects`) and the instruction; no goal, no GT program, no GT objects."""
    graph = task.init_graph()
    view = scene_view(domain, graph, scene_objects(graph, task.instruction))
    return view.env_objects, view.initial


VH_REPORT_FILES = frozenset({"results.json", "summary.md", "errors.png"})


def is_vh_report(path: Path) -> bool:
    names = {p.name for p in Path(path).iterdir()}
    return "results.json" in names and names <= VH_REPORT_FILES


def write_report(out: Path, results: dict[str, list[Judgement]]) -> list[Path]:
    """results.json (per variant: summary + judgements), summary.md and errors.png, as one directory renamed
    into place; an existing `out` is replaced only if it is an earlier such report (compiler.atomic)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from compiler.atomic import publish_dir

    summaries = {k: summarize(v) for k, v in results.items()}
    payload = {k: {"summary": summaries[k], "judgements": [asdict(j) for j in v]} for k, v in results.items()}

    def fill(tmp: Path) -> None:
        (tmp / "results.json").write_text(json.dumps(payload, indent=1), encoding="utf-8")
        (tmp / "summary.md").write_text(markdown_table(summaries), encoding="utf-8")
        cats = [*ERROR_CATEGORIES, "unsupported", "other"]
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


def markdown_table(summaries: dict[str, dict]) -> str:
    """One row per variant: success (instance-level goal, as EAI; class-level), executability, error categories
    (% of tasks), plan latency."""
    cats = [*ERROR_CATEGORIES, "unsupported", "other"]
    head = ("| variant | tasks | success % | class-level success % | executable % | " + " | ".join(cats)
            + " | plan s median | plan s p90 |\n")
    head += "|" + "---|" * (7 + len(cats)) + "\n"
    rows = "".join(f"| {k} | {s['tasks']} | {s['success']} | {s['class_success']} | {s['executable']} | "
                   + " | ".join(str(s["errors"][c]) for c in cats)
                   + f" | {s['latency_s']['median']} | {s['latency_s']['p90']} |\n" for k, s in summaries.items())
    return head + rows
