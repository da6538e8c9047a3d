"""Readable closed-loop traces on the terminal (rich): subtasks, low-level actions, events, decisions,
scene-graph changes and the outcome."""

from __future__ import annotations

from rich.console import Console
from rich.markup import escape

from graphthink.loop import Episode, SubtaskRecord, Trace

# who made a replanning decision (Decision.source), as the trace says it; "budget" needs no name: its reason says it
DECIDED_BY = {"rule": "rules", "llm": "model", "scripted": "script"}


class TracePrinter:
    def __init__(self, console: Console, quiet: bool = False) -> None:
        self.console, self.quiet = console, quiet

    def header(self, episode: Episode, ablation: str, replanner: str) -> None:
        if self.quiet:
            return
        c = self.console
        c.rule(f"[bold]{escape(episode.id)}[/]")
        c.print(f"[bold]instruction[/] {escape(episode.instruction)}")
        noise = f", noise miss={episode.noise.miss} wrong={episode.noise.wrong_relation}" if episode.noise else ""
        c.print(f"[bold]world[/] {episode.floor_plan} seed {episode.seed}{noise}   [bold]ablation[/] {ablation}"
                f"   [bold]replanner[/] {replanner}")
        c.print(f"[bold]plan[/] {escape(', '.join(s.text() for s in episode.plan)) or '(empty)'}")

    def subtask(self, rec: SubtaskRecord) -> None:
        if self.quiet:
            return
        c = self.console
        mark = "[green]✓[/]" if rec.ok else "[red]✗[/]"
        c.print(f"{mark} [bold cyan][{rec.index}] {escape(rec.step)}[/]")
        for a in rec.actions:
            tag = "[dim](policy)[/] " if a["recovery"] else ""
            style = "" if a["ok"] else "red"
            c.print(f"    {tag}{escape(a['action'])} [dim]→[/] [{style or 'default'}]{escape(a['message'])}[/]")
        for change in rec.scene_changes:
            sign = {"add": "+", "node+": "+", "remove": "-", "node-": "-"}.get(change.split(" ", 1)[0], "~")
            c.print(f"    [magenta]scene {sign}[/] [dim]{escape(change)}[/]")
        if rec.event is not None:
            ev = rec.event
            c.print(f"    [bold red]event[/] {ev['kind']}/{ev['error']}: {escape(ev['message'])}")
        d = rec.decision
        if d is not None and (d["verdict"] != "keep" or d["source"] != "rule"):
            color = {"revise": "yellow", "keep": "green", "give_up": "red"}.get(d["verdict"], "white")
            who = "" if d["source"] == "budget" else f" [dim]({DECIDED_BY.get(d['source'], d['source'])})[/]"
            c.print(f"    [bold {color}]{d['verdict'].upper().replace('_', ' ')}[/]{who}: {escape(d['reason'])}")
            for why in d["rejected"]:
                c.print(f"      [dim]not used: {escape(why)}[/]")
            if d["verdict"] == "revise":
                c.print(f"      [yellow]new plan[/] {escape(', '.join(d['plan'])) or '(empty)'}")

    def outcome(self, trace: Trace) -> None:
        c = self.console
        if not trace.goal_checked:
            verdict = ("[yellow]PLAN EXECUTED, GOAL NOT CHECKED[/] (the instruction matches no task template, "
                       "so there is no goal to check)") if trace.success else "[red]STOPPED[/]"
        else:
            verdict = "[bold green]SUCCESS[/]" if trace.success else "[bold red]FAILURE[/]"
        c.print(f"{verdict}  GC {trace.gc:.2f}  replans {trace.replans}  low-level steps {trace.steps}  "
                f"subtasks {len(trace.subtasks)}  [dim]({escape(trace.reason)})[/]")
