"""Benchmark: `gtc suggest` leave-one-out. Each subtask of a domain that has a translation is taken out, and the
model proposes its interface from its translation's steps (the first attempt of `gtc suggest`, same prompt,
grammar and repair), compared with the interface the domain declares; models side by side, same run.

    python bench/suggest_loo.py [--domain domains/virtualhome.gt] [--model base --model DIR ...] [--out FILE]

Per model: exact (pre and post both as declared), literal F1 (pre and post literals pooled, each tagged with its
side), proposals the compiler's `degenerate` check rejects, and seconds per proposal.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from compiler import check_file  # noqa: E402
from compiler.suggest import MAX_NEW_TOKENS, Skill, degenerate, interface_grammar, prompt, repair  # noqa: E402
from gtdomain.ir import Domain, Subtask  # noqa: E402


def without(domain: Domain, name: str) -> Domain:
    """The domain as if `name` had never been declared (its subtask and its translations gone)."""
    return domain.model_copy(update={
        "subtasks": tuple(s for s in domain.subtasks if s.name != name),
        "translations": {t: {k: v for k, v in table.items() if k != name}
                         for t, table in domain.translations.items()}})


def held_out(domain: Domain, target: str) -> list[tuple[Subtask, Skill]]:
    """Every subtask with effects and a translation for `target`, as the skill `gtc suggest` would be asked."""
    out = []
    for sub in domain.subtasks:
        tr = domain.translations.get(target, {}).get(sub.name)
        if tr is None or not sub.post:
            continue
        steps = tuple((s.action, tuple(a.text() for a in s.args)) for s in tr.steps)
        out.append((sub, Skill(sub.name, tuple((p.name, p.classes) for p in sub.params), steps, target)))
    return out


def score(sub: Subtask, pre: tuple[str, ...], post: tuple[str, ...]) -> tuple[bool, int, int, int]:
    """(exact, true positives, proposed, declared) over side-tagged literals."""
    want = {("pre", x.text()) for x in sub.pre} | {("post", x.text()) for x in sub.post}
    got = {("pre", x) for x in pre} | {("post", x) for x in post}
    return want == got, len(want & got), len(got), len(want)


def main() -> int:
    from graphthink.planner.backends import make_backend

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domain", default="domains/virtualhome.gt")
    ap.add_argument("--model", action="append", help="base, planner or an adapter/model directory (repeatable)")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    domain = check_file(Path(args.domain))[0]
    if domain is None:
        print(f"error: {args.domain} does not compile (run gtc check {args.domain})", file=sys.stderr)
        return 2
    target = next(iter(domain.translations))
    cases = held_out(domain, target)
    lines = [f"{args.domain}: {len(cases)} subtasks held out one at a time (target {target}); machine "
             f"{platform.processor() or platform.machine()}", "",
             "| model | exact | literal F1 | degenerate | s/proposal (median) |", "|---|---|---|---|---|"]
    details = []
    for model in args.model or ["base"]:
        try:
            backend = make_backend("transformers", model)
        except (OSError, RuntimeError, ValueError) as err:  # graphthink.models.ModelError is a RuntimeError
            print(f"error: {str(err).strip().splitlines()[0]}", file=sys.stderr)
            return 2
        exact = tp = proposed = declared = bad = 0
        seconds = []
        for i, (sub, skill) in enumerate(cases):
            rest = without(domain, sub.name)
            t0 = time.perf_counter()
            raw = backend.generate([prompt(rest, skill)], MAX_NEW_TOKENS, constraint=interface_grammar(rest, skill))[0]
            if i:  # the first proposal warms up
                seconds.append(time.perf_counter() - t0)
            proposal = repair(rest, skill, raw)
            ok, hit, got, want = score(sub, proposal.pre, proposal.post)
            exact, tp, proposed, declared = exact + ok, tp + hit, proposed + got, declared + want
            bad += bool(degenerate(proposal))
            details.append(f"- {model} {sub.name}: {'exact' if ok else 'differs'}; proposed pre "
                           f"{', '.join(proposal.pre) or 'none'} / post {', '.join(proposal.post) or 'none'}; "
                           f"declared pre {', '.join(x.text() for x in sub.pre) or 'none'} / post "
                           f"{', '.join(x.text() for x in sub.post)}")
        p, r = tp / max(proposed, 1), tp / max(declared, 1)
        f1 = 2 * p * r / (p + r) if p + r else 0.0
        lines.append(f"| {model} | {exact} / {len(cases)} | {f1:.2f} | {bad} | "
                     f"{statistics.median(seconds) if seconds else 0.0:.2f} |")
        print(lines[-1], flush=True)
    text = "\n".join([*lines, "", *details]) + "\n"
    print(text)
    if args.out:
        args.out.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
