"""Human-readable rendering of `gtc explain`: the binding, or the precondition that fails."""

from __future__ import annotations

from compiler.taskgraph import Transition
from gtdomain.ir import Domain

MARKS = {"established": "✓", "open": "·", "violated": "✗"}


def render_explanation(domain: Domain, source: str, target: str, tr: Transition) -> str:
    subs = domain.subtask_by_name
    p, q = subs[source], subs[target]
    verdict = "EDGE" if tr.edge else "NO EDGE"
    how = {"compatibility": "transition compatibility", "allow": "allow override", "forbid": "forbid override"}
    lines = [f"{p.label} {p.signature()} -> {q.label} {q.signature()}: {verdict}"
             + (f" ({how.get(tr.origin, tr.origin)})" if tr.origin else "")]
    if tr.reason:
        lines.append(f"  {tr.reason}")
    post = ", ".join(lit.text() for lit in p.post) or "none"
    pre = ", ".join(lit.text() for lit in q.pre) or "none"
    lines.append(f"  effects of {source}: {post}")
    lines.append(f"  preconditions of {target}: {pre}")
    if tr.binding:
        lines.append("  binding: " + ", ".join(f"{k} = {v}" for k, v in tr.binding.items()))
    for check in tr.checks:
        detail = {"established": f"established by {check.by}", "open": "open: " + (check.by or "not changed by "
                  + source), "violated": f"violated: {check.by}"}[check.status]
        lines.append(f"    {MARKS[check.status]} {check.literal:<28} {detail}")
    return "\n".join(lines)
