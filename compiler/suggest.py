"""`gtc suggest FILE NAME "STEP; STEP"`: ask an LLM for a new skill's precondition/effect interface.

The paper's LLM-assisted transition analysis, made safe for a small model: the model (bundled
SmolLM2-135M-Instruct, greedy) writes `pre: ... / post: ...` under a grammar that admits only the domain's
declared predicates, with the right arity, over the skill's parameters (and the constants of its steps) whose
meta-classes fit how the domain uses each predicate. The proposal is repaired (duplicates, contradictions and
effects that repeat a precondition dropped), written as .gt text, and compiled together with
the domain (a temporary file that extends it). Only a proposal that compiles is printed as a suggestion, with
the task-graph edges it would add; otherwise gtc says why the model's proposals did not check.

NAME is `Skill` (parameter classes inferred from how the domain's translations use the same actions) or
`Skill(o: clothes, w: washer)`. STEPs are actions of one of the domain's targets: `WALK(o); PUTBACK(o, w)`.
The model runs on the runtime's transformers backend (graphthink.planner.backends, the planner's own decoding
with xgrammar), found by name only when a suggestion is asked for: gtc never imports the runtime, and without it
installed every other command works. `suggest()` also takes any gtdomain.decoding.GrammarBackend.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys
import tempfile
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path

from compiler import check_file
from compiler.diagnostics import did_you_mean, render_text
from gtdomain.decoding import GrammarBackend
from gtdomain.ir import Domain, Subtask

RUNTIME_BACKENDS = "graphthink.planner.backends"  # imported by name when suggesting, never statically
DEFAULT_MODEL = "base"  # the runtime's name for the bundled SmolLM2-135M-Instruct (not the trained planner)
MAX_LITERALS = 4
MAX_NEW_TOKENS = 64
ATTEMPTS = 3
_STEP = re.compile(r"^\s*([A-Za-z_]\w*)\s*\(([^()]*)\)\s*$")
_NAME = re.compile(r"^\s*([A-Za-z_]\w*)\s*(?:\((.*)\))?\s*$")
_LIT = re.compile(r"(not\s+)?([A-Za-z_]\w*)(?:\(([^()]*)\))?")


class SuggestError(ValueError):
    """Bad input (unknown action, malformed step): one line, exit code 2."""


@dataclass(frozen=True)
class Skill:
    name: str
    params: tuple[tuple[str, tuple[str, ...]], ...]  # (name, meta-classes)
    steps: tuple[tuple[str, tuple[str, ...]], ...]  # (action, args)
    target: str

    @property
    def param_names(self) -> tuple[str, ...]:
        return tuple(p for p, _ in self.params)

    def constants(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(a for _, args in self.steps for a in args if a not in self.param_names))

    def signature(self) -> str:
        params = ", ".join(p + ": " + " | ".join(c) for p, c in self.params)
        return f"{self.name}({params})"

    def translation(self) -> str:
        steps = "; ".join(f"{a}({', '.join(args)})" for a, args in self.steps)
        return f"{self.name}({', '.join(self.param_names)}) => {steps}"


@dataclass(frozen=True)
class Proposal:
    pre: tuple[str, ...]
    post: tuple[str, ...]
    raw: str
    repairs: tuple[str, ...] = ()

    def gt(self, skill: Skill) -> str:
        pre = ", ".join(self.pre) or "none"
        post = ", ".join(self.post) or "none"
        return (f'subtask {skill.signature()} "{skill.name}" {{\n  pre  {pre}\n  post {post}\n}}\n\n'
                f"translate {skill.target} {{\n  {skill.translation()}\n}}\n")


# ---------------------------------------------------------------------------------------------- input

def parse_steps(text: str) -> tuple[tuple[str, tuple[str, ...]], ...]:
    steps = []
    for part in (p for p in text.split(";") if p.strip()):
        m = _STEP.match(part)
        if m is None:
            raise SuggestError(f"step {part.strip()!r} must be written ACTION(arg, ...)")
        steps.append((m.group(1), tuple(a.strip() for a in m.group(2).split(",") if a.strip())))
    if not steps:
        raise SuggestError("no steps given: write them like \"WALK(o); GRAB(o)\"")
    return tuple(steps)


def pick_target(domain: Domain, steps) -> str:
    actions = {t.name: {a.name: len(a.params) for a in t.actions} for t in domain.targets}
    for target, acts in actions.items():
        if all(acts.get(a) == len(args) for a, args in steps):
            return target
    if not actions:
        raise SuggestError(f"domain '{domain.name}' declares no target, so the steps cannot be translated")
    best = max(actions, key=lambda t: sum(a in actions[t] for a, _ in steps))
    for a, args in steps:
        if a not in actions[best]:
            hint = did_you_mean(a, actions[best])
            raise SuggestError(f"'{a}' is not an action of target '{best}'" + (f"; {hint}" if hint else ""))
        if actions[best][a] != len(args):
            raise SuggestError(f"action '{a}' of '{best}' takes {actions[best][a]} argument(s), {len(args)} given")
    raise SuggestError("no target has all of these actions")


def infer_classes(domain: Domain, target: str, steps, param: str) -> tuple[str, ...]:
    """The meta-classes the domain's own translations give `param`'s positions (most specific use wins)."""
    uses: dict[tuple[str, int], Counter] = defaultdict(Counter)
    for tr in domain.translations.get(target, {}).values():
        sub = domain.subtask_by_name[tr.subtask]
        classes = {tp: p.classes for tp, p in zip(tr.params, sub.params, strict=True)}
        for s in tr.steps:
            for i, term in enumerate(s.args):
                if term.kind == "param" and not term.suffix:
                    uses[(s.action, i)][classes[term.value]] += 1
    score: Counter = Counter()
    for action, args in steps:
        for i, a in enumerate(args):
            if a == param and uses.get((action, i)):
                c = uses[(action, i)]
                for cls, _ in c.items():
                    score[cls] += 1.0 / len(c)
    if score:
        return max(score, key=lambda c: (score[c], -_size(domain, c)))
    widest = max(domain.metaclasses, key=lambda m: len(m.members))
    return (widest.name,)


def _size(domain: Domain, classes: tuple[str, ...]) -> int:
    return len({m for c in classes for m in domain.metaclass_by_name[c].members})


def parse_skill(domain: Domain, name: str, steps_text: str) -> Skill:
    m = _NAME.match(name)
    if m is None:
        raise SuggestError(f"skill name {name!r} must be Name or Name(p: class, ...)")
    skill_name, declared = m.group(1), m.group(2)
    if skill_name in domain.subtask_by_name:
        raise SuggestError(f"domain '{domain.name}' already has a subtask '{skill_name}'")
    steps = parse_steps(steps_text)
    target = pick_target(domain, steps)
    members = {x for mc in domain.metaclasses for x in mc.members}
    params: list[tuple[str, tuple[str, ...]]] = []
    if declared is not None:
        for part in (p for p in declared.split(",") if p.strip()):
            pname, _, cls = part.partition(":")
            classes = tuple(c.strip() for c in cls.split("|") if c.strip())
            for c in classes:
                if c not in domain.metaclass_by_name:
                    hint = did_you_mean(c, domain.metaclass_by_name)
                    raise SuggestError(f"unknown meta-class '{c}'" + (f"; {hint}" if hint else ""))
            params.append((pname.strip(), classes))
    else:
        names = dict.fromkeys(a for _, args in steps for a in args if a not in members)
        params = [(p, ()) for p in names]
    params = [(p, c or infer_classes(domain, target, steps, p)) for p, c in params]
    known = {p for p, _ in params} | members
    for _, args in steps:
        for a in args:
            if a not in known:
                raise SuggestError(f"'{a}' in the steps is neither a parameter of {skill_name} nor an object of "
                                   f"the domain")
    return Skill(skill_name, tuple(params), steps, target)


# ---------------------------------------------------------------------------------------------- model

def runtime_backend(model: str | None) -> GrammarBackend:
    """The runtime's transformers backend over `model` (a model directory; default the bundled base)."""
    try:
        backends = importlib.import_module(RUNTIME_BACKENDS)
    except ImportError as err:
        raise SuggestError(f"gtc suggest runs the model on the graphthink runtime, which is not importable "
                           f"({err})") from None
    try:
        return backends.make_backend("transformers", model or DEFAULT_MODEL)
    except (OSError, RuntimeError) as err:
        raise SuggestError(str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__) from None


def _members(domain: Domain, classes: tuple[str, ...]) -> frozenset[str]:
    return frozenset(m for c in classes for m in domain.metaclass_by_name[c].members)


def argument_options(domain: Domain, skill: Skill) -> dict[str, list[list[str]]]:
    """Per predicate and argument position, the skill's terms that fit: those sharing members with what the
    domain's subtasks put there (`is_on(x)` is only ever said of switchables, so not of clothes)."""
    used: dict[tuple[str, int], set[str]] = defaultdict(set)
    for sub in domain.subtasks:
        classes = {p.name: p.classes for p in sub.params}
        for lit in (*sub.pre, *sub.post):
            for i, t in enumerate(lit.args):
                if t.kind == "param" and not t.suffix:
                    used[(lit.predicate, i)] |= _members(domain, classes[t.value])
                elif t.kind == "const":
                    used[(lit.predicate, i)].add(t.value)
    terms = {p: _members(domain, c) for p, c in skill.params} | {c: frozenset({c}) for c in skill.constants()}
    out = {}
    for p in domain.predicates:
        positions = []
        for i in range(len(p.params)):
            seen = used.get((p.name, i))
            positions.append([t for t, m in terms.items() if not seen or m & seen])
        if all(positions):
            out[p.name] = positions
    return out


def interface_grammar(domain: Domain, skill: Skill) -> str:
    """EBNF (xgrammar) of `pre: LITS\npost: LITS\n` over declared predicates and the skill's terms that fit."""
    options = argument_options(domain, skill)
    rules, atoms = [], []
    for pred, positions in options.items():
        if not positions:
            atoms.append(f'"{pred}"')
            continue
        parts = []
        for i, terms in enumerate(positions):
            rules.append(f"arg_{pred}_{i} ::= " + " | ".join(f'"{t}"' for t in terms))
            parts.append(f"arg_{pred}_{i}")
        atoms.append(f'"{pred}(" ' + ' ", " '.join(parts) + ' ")"')
    more = ' (", " lit)?' * (MAX_LITERALS - 1)
    return "\n".join([  # an effect list starts with a positive literal: a skill makes something true
        'root ::= "pre: " pre "\\npost: " post "\\n"',
        'pre ::= "none" | lits',
        f"lits ::= lit{more}",
        f"post ::= atom{more}",
        'lit ::= "not " atom | atom',
        "atom ::= " + " | ".join(atoms),
        *rules,
    ])


def prompt(domain: Domain, skill: Skill, feedback: str = "", attempt: int = 0) -> str:
    preds = "\n".join(f"- {p.name}{'(' + ', '.join(p.params) + ')' if p.params else ''}: {p.gloss}"
                      for p in domain.predicates)
    table = domain.translations.get(skill.target, {})
    wanted = {a for a, _ in skill.steps}

    def overlap(sub: Subtask) -> tuple:
        tr = table.get(sub.name)
        return (len(wanted & {s.action for s in tr.steps}) if tr else -1, bool(sub.pre), len(sub.post))

    ranked = sorted((s for s in domain.subtasks if s.name in table and s.post), key=overlap, reverse=True)
    shots = ranked[attempt:attempt + 3] or ranked[:3]  # each retry shows other examples
    blocks = []
    for sub in shots:
        tr = table[sub.name]
        steps = "; ".join(f"{s.action}({', '.join(a.text() for a in s.args)})" for s in tr.steps)
        blocks.append(f"Skill: {sub.signature()}\nSteps: {steps}\n"
                      f"pre: {', '.join(x.text() for x in sub.pre) or 'none'}\n"
                      f"post: {', '.join(x.text() for x in sub.post)}\n")
    steps = "; ".join(f"{a}({', '.join(args)})" for a, args in skill.steps)
    sig = f"{skill.name}({', '.join('|'.join(c) for _, c in skill.params)})"
    note = f"A previous answer was rejected: {feedback}\n" if feedback else ""
    return (f"Write the preconditions (pre) and effects (post) of a robot skill, using only these predicates:\n"
            f"{preds}\n\n" + "\n".join(blocks) + f"\n{note}Skill: {sig} with parameters "
            f"{', '.join(skill.param_names) or '(none)'}\nSteps: {steps}\n")


# ---------------------------------------------------------------------------------------------- checking

def repair(domain: Domain, skill: Skill, raw: str) -> Proposal:
    """Parse `pre: ...\\npost: ...`, keeping declared predicates over the skill's terms; drop duplicates and
    contradictions (the first mention wins)."""
    sections = {"pre": "", "post": ""}
    for line in raw.splitlines():
        key, _, body = line.partition(":")
        if key.strip() in sections and not sections[key.strip()]:
            sections[key.strip()] = body
    options = argument_options(domain, skill)
    terms = set(skill.param_names) | set(skill.constants())
    notes: list[str] = []
    out = {}
    for key, body in sections.items():
        seen: dict[tuple, bool] = {}
        lits = []
        for m in _LIT.finditer(body):
            neg, pred, args = bool(m.group(1)), m.group(2), tuple(a.strip() for a in (m.group(3) or "").split(",")
                                                                    if a.strip())
            if pred == "none" and not args:
                continue
            fits = pred in options and len(options[pred]) == len(args) and all(
                a in ok for a, ok in zip(args, options[pred], strict=True))
            if not fits:
                notes.append(f"dropped {m.group(0).strip()!r} from {key} (not a declared predicate over "
                             f"{', '.join(sorted(terms)) or 'no terms'} of fitting classes)")
                continue
            atom = (pred, args)
            if atom in seen:
                if seen[atom] == neg:
                    notes.append(f"dropped {m.group(0).strip()!r} from {key}: it contradicts an earlier literal")
                continue
            seen[atom] = not neg
            lits.append(("not " if neg else "") + pred + (f"({', '.join(args)})" if args else ""))
        out[key] = tuple(lits)
    post = tuple(x for x in out["post"] if x not in out["pre"])
    notes += [f"dropped {x!r} from post: it is already a precondition" for x in out["post"] if x in out["pre"]]
    return Proposal(out["pre"], post, raw, tuple(notes))


def degenerate(proposal: Proposal) -> list[str]:
    """What makes a proposal meaningless before it is compiled: a literal relating a term to itself
    (`inside(o, o)`), an effect that is one of the preconditions."""
    problems = []
    for key, lits in (("pre", proposal.pre), ("post", proposal.post)):
        for lit in lits:
            m = _LIT.search(lit)
            args = [a.strip() for a in (m.group(3) or "").split(",") if a.strip()] if m else []
            twice = sorted({a for a in args if args.count(a) > 1})
            if twice:
                problems.append(f"degenerate proposal: {key} {lit!r} relates {twice[0]!r} to itself")
    problems += [f"degenerate proposal: post {lit!r} is also a precondition (it would change nothing)"
                 for lit in proposal.post if lit in proposal.pre]
    return problems


def check(path: Path, skill: Skill, proposal: Proposal):
    """Compile the domain with the candidate appended; (domain or None, problems as text). A degenerate
    proposal (`degenerate`) is rejected without compiling."""
    if not proposal.post:
        return None, ["the proposal has no effects, so the skill would change nothing"]
    bad = degenerate(proposal)
    if bad:
        return None, bad
    with tempfile.TemporaryDirectory(prefix="gtc-suggest-") as tmp:
        cand = Path(tmp) / f"{path.stem}_{skill.name}.gt"
        header = f'domain {skill.name.lower()}_candidate "candidate {skill.name}"\nextends "{path.resolve()}"\n\n'
        cand.write_text(header + proposal.gt(skill), encoding="utf-8")
        domain, diags, texts = check_file(cand)
        errors = [render_text(d, texts).splitlines()[0] for d in diags if d.is_error]
    return (domain if not errors else None), errors


def edge_lines(base: Domain, cand: Domain, name: str) -> list[str]:
    old = base.edge_set
    lines = []
    for e in cand.edges:
        if (e.source, e.target) in old:
            continue
        why = f"established {', '.join(e.established)}" if e.established else ""
        if e.origin == "compatibility" and not e.established:
            why = f"{e.target} has no preconditions" if not cand.subtask_by_name[e.target].pre else ""
        lines.append(f"  {e.source} -> {e.target}   ({e.origin}{': ' + why if why else ''})")
    gone = [f"  {s} -> {t}" for s, t in sorted(old - cand.edge_set)]
    if gone:
        lines.append("edges it would remove:")
        lines += gone
    return lines


def suggest(args: argparse.Namespace, backend: GrammarBackend | None = None) -> int:
    """Entry point of `gtc suggest`; returns the exit code (0 checked suggestion, 1 none checked, 2 bad input).
    `backend` decodes (greedy, under the interface grammar); None: `runtime_backend(args.model)`."""
    path = Path(args.file)
    base, diags, texts = check_file(path)
    if base is None:
        for d in diags:
            if d.is_error:
                print(render_text(d, texts), file=sys.stderr)
        return 2 if any(d.code == "E801" for d in diags) else 1
    try:
        skill = parse_skill(base, args.name, args.steps)
        backend = backend or runtime_backend(args.model)
    except SuggestError as err:
        print(f"gtc suggest: error: {err}", file=sys.stderr)
        return 2
    grammar = interface_grammar(base, skill)
    print(f"skill {skill.signature()}  (target {skill.target}; steps {skill.translation().split('=> ')[1]})")
    feedback, tried = "", []
    for attempt in range(1, ATTEMPTS + 1):
        raw = backend.generate([prompt(base, skill, feedback, attempt - 1)], MAX_NEW_TOKENS, constraint=grammar)[0]
        proposal = repair(base, skill, raw)
        cand, problems = check(path, skill, proposal)
        tried.append((proposal, problems))
        if cand is not None:
            print(f"\nproposal (attempt {attempt}, checked by the compiler) — review before adding it to {path}:\n")
            for note in proposal.repairs:
                print(f"// repaired: {note}")
            print(proposal.gt(skill))
            added = edge_lines(base, cand, skill.name)
            print(f"edges it would add ({sum(1 for x in added if '->' in x and x.startswith('  '))}):"
                  if added else "it would add no edges")
            print("\n".join(added))
            return 0
        feedback = "; ".join(problems)[:300]
    print("\nthe model's proposal did not check; here is why:", file=sys.stderr)
    for i, (proposal, problems) in enumerate(tried, 1):
        shown = proposal.raw.strip().replace("\n", " / ") or "(empty)"
        print(f"  attempt {i}: {shown}", file=sys.stderr)
        for p in [*proposal.repairs, *problems]:
            print(f"    - {p}", file=sys.stderr)
    print(f"write the interface yourself:\n\nsubtask {skill.signature()} {{\n  pre  ...\n  post ...\n}}\n"
          f"translate {skill.target} {{\n  {skill.translation()}\n}}", file=sys.stderr)
    return 1
