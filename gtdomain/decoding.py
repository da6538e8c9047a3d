"""Decoding grammar: an EBNF (xgrammar / GBNF syntax) whose language is exactly the graph-valid plans.

A plan `<think>…</think><answer>{"high_level": ["S1", ...]}</answer>` (json.dumps spacing) is in the language
when its first step is a start subtask, every next step is a successor of the previous one in the task graph,
and every argument is an environment object of one of its parameter's meta-classes. A trailing argument with a
default may be omitted when the default is itself an allowed object. One nonterminal per node, `after_X`, lists
the steps that may follow X; with `max_steps` the nonterminals are also indexed by the steps still allowed.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from typing import Protocol

from gtdomain.ir import Domain, Subtask

PREFIX = '<answer>{"high_level": ['
SUFFIX = "]}</answer>"


class GrammarBackend(Protocol):
    """An LLM that decodes under an EBNF grammar: the runtime's backends (graphthink.planner.backends) are
    ones; `gtc suggest` is handed one and never builds its own."""

    def generate(self, prompts: Sequence[str], max_new_tokens: int = 256, *, temperature: float = 0.0,
                 constraint: str | None = None) -> list[str]: ...


def _lit(text: str) -> str:
    return json.dumps(text)  # a JSON string literal is a valid EBNF string literal


def _think_rule(think: str) -> str:
    if think == "free":
        return "[^<]*"
    if think == "empty":
        return '""'
    if think.startswith("max:") and think[4:].isdigit():
        return "[^<]{0," + think[4:] + "}"
    return _lit(think)


def allowed_objects(domain: Domain, env_objects: Mapping[str, Iterable[str]], sub: Subtask) -> list[list[str]]:
    """Per parameter of `sub`: the environment objects of its meta-classes (sorted, unique): listed under one of
    them, or listed under another class and a member of one of them (a Mug listed as mov is heatable)."""
    env = {c: set(v) for c, v in env_objects.items()}
    present = set().union(*env.values()) if env else set()
    out = []
    for p in sub.params:
        members = {m for c in p.classes if c in domain.metaclass_by_name for m in domain.metaclass_by_name[c].members}
        out.append(sorted(set().union(*(env.get(c, set()) for c in p.classes)) | (present & members)))
    return out


def _usable(domain: Domain, env_objects: Mapping[str, Iterable[str]]) -> dict[str, list[list[str]]]:
    out = {}
    for sub in domain.subtasks:
        pools = allowed_objects(domain, env_objects, sub)
        if all(pools):
            out[sub.name] = pools
    return out


def _args_rule(sub: Subtask, pools: list[list[str]], names: dict[tuple[str, ...], str]) -> str:
    """`"(" o ", " s ")"` with optional trailing defaulted arguments."""
    refs = []
    for pool in pools:
        key = tuple(pool)
        names.setdefault(key, f"objs_{len(names)}")
        refs.append(names[key])
    required = len(pools)
    while required > 0:
        p = sub.params[required - 1]
        if p.default is None or p.default not in pools[required - 1]:
            break
        required -= 1
    body = " \", \" ".join(refs[:required])
    tail = ""
    for i in range(len(refs) - 1, required - 1, -1):
        sep = '", " ' if i > 0 else ""
        tail = f"({sep}{refs[i]}{(' ' + tail) if tail else ''})?"
    inner = " ".join(x for x in (body, tail) if x)
    return f'{_lit(sub.name + "(")} {inner} {_lit(")")}' if inner else _lit(sub.name + "()")


def plan_rules(domain: Domain, env_objects: Mapping[str, Iterable[str]], think: str = "free",
               max_steps: int | None = None, min_steps: int = 1, after: str | None = None) -> dict[str, str]:
    """The rules (name -> EBNF body, `root` first, `plan` the plan's steps) of the grammar of the graph-valid
    plans over `env_objects` (meta-class -> names). `think`: "free" (any text without '<'), "empty", "max:N" (at
    most N characters) or a fixed text. Plans have `min_steps` to `max_steps` (None: unbounded) steps. With
    `after`, the plan continues the task graph after that subtask: its first step is one of its successors (a
    start subtask when none of them has objects)."""
    usable = _usable(domain, env_objects)
    starts = [s for s in domain.start_subtasks if s in usable]
    if not starts:
        raise ValueError("no graph-valid plan over these objects: no start subtask has objects for its arguments")
    if min_steps < 1 or (max_steps is not None and max_steps < min_steps):
        raise ValueError("need 1 <= min_steps <= max_steps")
    firsts = [t for t in domain.successors.get(after, ()) if t in usable] if after in usable else []
    names: dict[tuple[str, ...], str] = {}
    order = [s.name for s in domain.subtasks if s.name in usable]
    rules = {"root": f'"<think>" think "</think>" {_lit(PREFIX)} plan {_lit(SUFFIX)}', "think": _think_rule(think)}
    for name in order:
        rules[f"step_{name}"] = f"{_args_rule(domain.subtask_by_name[name], usable[name], names)} \"\\\"\""
    positional = max_steps is not None or min_steps > 1
    # after_X (unbounded) or after_X_i: X was step i; "" ends the plan, the alternatives continue it.
    last = (max_steps if max_steps is not None else min_steps) if positional else 1

    def after_rule(name: str, i: int) -> str:
        return f"after_{name}_{i}" if positional else f"after_{name}"

    def nxt(i: int) -> int:
        return i + 1 if positional and (max_steps is not None or i < min_steps) else i

    def alts(nodes: Iterable[str], i: int) -> str:
        return " | ".join(f"step_{n} {after_rule(n, i)}" for n in nodes)

    rules["plan"] = f"\"\\\"\" ({alts(firsts or starts, 1)})"
    for name in order:
        succ = [t for t in domain.successors.get(name, ()) if t in usable]
        for i in range(1, last + 1):
            parts = []
            if i >= min_steps:
                parts.append('""')
            if succ and (max_steps is None or i < max_steps):
                parts.append(f"\", \\\"\" ({alts(succ, nxt(i))})")
            rules[after_rule(name, i)] = " | ".join(parts) or chr(34) * 2
    for pool, rule in names.items():
        rules[rule] = " | ".join(_lit(o) for o in pool)
    return rules


def ebnf(rules: Mapping[str, str]) -> str:
    """The grammar text of `rules` (name -> body), one rule a line, in order."""
    return "".join(f"{name} ::= {body}\n" for name, body in rules.items())


def plan_grammar(domain: Domain, env_objects: Mapping[str, Iterable[str]], think: str = "free",
                 max_steps: int | None = None, min_steps: int = 1) -> str:
    """EBNF for the graph-valid plans over `env_objects` (see `plan_rules`)."""
    return ebnf(plan_rules(domain, env_objects, think, max_steps, min_steps))


def decoding_spec(domain: Domain) -> dict:
    """What a runtime needs to build the grammar for any object set (written into the build dir)."""
    return {
        "domain": domain.name,
        "envelope": {"think_open": "<think>", "think_close": "</think>", "prefix": PREFIX, "suffix": SUFFIX,
                     "step_separator": ", ", "arg_separator": ", "},
        "start": list(domain.start_subtasks),
        "successors": {k: list(v) for k, v in domain.successors.items()},
        "subtasks": {s.name: [{"name": p.name, "classes": list(p.classes), "default": p.default} for p in s.params]
                     for s in domain.subtasks},
    }
