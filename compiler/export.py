"""Task-graph and translation-table files of a build: node-link JSON, DOT, GraphML, per-target tables."""

from __future__ import annotations

import json
from pathlib import Path

import networkx as nx

from gtdomain.ir import Domain


def task_graph(domain: Domain) -> nx.DiGraph:
    g = nx.DiGraph(name=domain.name)
    for s in domain.subtasks:
        g.add_node(s.name, label=s.label, signature=s.signature(), template=s.template,
                   start=s.name in domain.start_subtasks)
    for e in domain.edges:
        g.add_edge(e.source, e.target, origin=e.origin,
                   binding=", ".join(f"{k}={v}" for k, v in e.binding.items()),
                   established="; ".join(e.established))
    return g


def _dot_id(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(domain: Domain) -> str:
    lines = [f"digraph {_dot_id(domain.name)} {{", "  rankdir=LR;", '  node [shape=box, fontname="Helvetica"];']
    for s in domain.subtasks:
        style = ", style=bold" if s.name in domain.start_subtasks else ""
        lines.append(f"  {_dot_id(s.name)} [label={_dot_id(f'[{s.label}] {s.signature()}')}{style}];")
    for e in domain.edges:
        style = " [style=dashed, color=gray40]" if e.origin == "allow" else ""
        lines.append(f"  {_dot_id(e.source)} -> {_dot_id(e.target)}{style};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def translation_tables(domain: Domain) -> dict[str, dict[str, list[str]]]:
    """target -> subtask -> low-level steps as text (`GotoLocation(s)`)."""
    return {target: {name: [f"{st.action}({', '.join(a.text() for a in st.args)})" for st in tr.steps]
                     for name, tr in table.items()}
            for target, table in domain.translations.items()}


def write_graph_files(domain: Domain, out: Path) -> list[str]:
    g = task_graph(domain)
    (out / "taskgraph.json").write_text(json.dumps(nx.node_link_data(g, edges="edges"), indent=1), encoding="utf-8")
    (out / "taskgraph.dot").write_text(to_dot(domain), encoding="utf-8")
    nx.write_graphml(g, out / "taskgraph.graphml")
    return ["taskgraph.json", "taskgraph.dot", "taskgraph.graphml"]


def write_translation_files(domain: Domain, out: Path) -> list[str]:
    files = []
    (out / "translations").mkdir(exist_ok=True)
    for target, table in translation_tables(domain).items():
        name = f"translations/{target}.json"
        (out / name).write_text(json.dumps(table, indent=1), encoding="utf-8")
        files.append(name)
    return files
