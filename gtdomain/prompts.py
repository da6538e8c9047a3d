"""Prompt templates (jinja2) compiled from a domain: the task-graph prompt of paper 3.1.2, the baselines the
paper compares (zero-shot, few-shot, CoT, RAG) and the verification-feedback/correction prompt.

The domain-static parts (role, subtask nodes `[A] PickupObject(obj|mov)`, edges `A → B, C`, rules, output
format) are baked into the template text; the run-time slots are `objects` (meta-class -> names),
`instruction`, `examples` (list of {instruction, objects, answer}) and, for the correction prompt, `base`
(the rendered original prompt), `previous` (the model's answer) and `feedback` (list of messages).
"""

from __future__ import annotations

import functools
import json
import random
from collections import deque
from collections.abc import Mapping, Sequence
from itertools import product

import jinja2

from gtdomain.ir import Domain, Literal, Subtask, TaskType

STRATEGIES = ("task_graph", "compact", "compact_rag", "zero_shot", "few_shot", "cot", "rag")
OUTPUT_FORMAT = '<think>reasoning</think><answer>{"high_level": ["Action(Arg, ...)", ...]}</answer>'

_ENV = jinja2.Environment(undefined=jinja2.StrictUndefined, keep_trailing_newline=True, autoescape=False)


def plan_classes(domain: Domain) -> list[str]:
    """Meta-classes that subtask parameters use, in declaration order (fixture-only classes are left out)."""
    used = {c for s in domain.subtasks for p in s.params for c in p.classes}
    return [m.name for m in domain.metaclasses if m.name in used]


def listed_classes(domain: Domain) -> list[str]:
    """The plan classes the compact prompt lists: in declaration order, a class whose members all belong to the
    classes listed before it is a refinement (heatable within obj | mov, knife within obj) and is left out, so
    each scene object is shown under the classes that define it."""
    members = {m.name: set(m.members) for m in domain.metaclasses}
    out: list[str] = []
    for name in plan_classes(domain):
        if not out or not members[name] <= set().union(*(members[c] for c in out)):
            out.append(name)
    return out


# ---------------------------------------------------------------- static parts

def role_text(domain: Domain) -> str:
    return "You are a household robot's high-level planner. Break the instruction into a sequence of subtasks."


def node_lines(domain: Domain) -> list[str]:
    return [f"[{s.label}] {s.signature()}" for s in domain.subtasks]


def edge_lines(domain: Domain) -> list[str]:
    """One line per source: `A → B, C, D` (labels), in subtask order."""
    label = {s.name: s.label for s in domain.subtasks}
    order = {s.name: i for i, s in enumerate(domain.subtasks)}
    lines = []
    for s in domain.subtasks:
        succ = sorted(domain.successors.get(s.name, ()), key=order.__getitem__)
        if succ:
            lines.append(f"{s.label} → {', '.join(label[t] for t in succ)}")
    return lines


def action_lines(domain: Domain) -> list[str]:
    """Subtasks without labels or graph (for the baselines): `PickupObject(obj|mov): pick up the o`."""
    out = []
    for s in domain.subtasks:
        gloss = s.template.replace("{", "").replace("}", "")
        out.append(f"{s.signature()}: {gloss}" if gloss else s.signature())
    return out


def class_lines(domain: Domain) -> list[str]:
    return [f"{m.name}: {m.description}" if m.description else m.name
            for m in domain.metaclasses if m.name in plan_classes(domain)]


def _defaults_rule(domain: Domain) -> str:
    pairs = [f"{s.name}→{p.default}" for s in domain.subtasks for p in s.params if p.default is not None]
    return "A last argument with a default may be left out (" + ", ".join(pairs) + ")." if pairs else ""


# ---------------------------------------------------------------- example plans (from the domain alone)

def _article(name: str) -> str:
    return ("an " if name[:1].lower() in "aeiou" else "a ") + name


def say(template: str, args: Mapping[str, str]) -> str:
    """Render a task `say` template: `{a o}` -> `an Apple`, `{the r}` -> `the CounterTop`, `{o}` -> `Apple`."""
    out = template
    for name, value in args.items():
        out = out.replace("{a " + name + "}", _article(value)).replace("{the " + name + "}", "the " + value)
        out = out.replace("{" + name + "}", value)
    return out


def _holds(counts: Mapping[tuple, int], lit: Literal, binding: Mapping[str, str]) -> bool:
    have = counts.get(lit.ground(dict(binding)), 0)
    return have >= lit.count if lit.positive else have == 0


def _apply(counts: dict[tuple, int], sub: Subtask, binding: Mapping[str, str]) -> dict[tuple, int]:
    out = dict(counts)
    for lit in sub.post:
        atom = lit.ground(dict(binding))
        out[atom] = out.get(atom, 0) + 1 if lit.positive else 0
    return {a: c for a, c in out.items() if c > 0}


def shortest_plan(domain: Domain, task: TaskType, args: Mapping[str, str], objects: Sequence[str],
                  max_depth: int = 6, max_states: int = 1_000_000) -> list[tuple[str, tuple[str, ...]]] | None:
    """Breadth-first search over ground states for the shortest graph path reaching the task goal
    (None when none within `max_depth` steps and `max_states` visited states)."""
    classes = {m.name: set(m.members) for m in domain.metaclasses}
    init: dict[tuple, int] = {lit.ground({}): 1 for lit in domain.init if lit.positive}
    if any(p.name == "exists" for p in domain.predicates):
        init.update({("exists", o): 1 for o in objects})
    goal_binding = {p.name: args.get(p.name, p.default or "") for p in task.params}
    starts = set(domain.start_subtasks)
    choices = []
    for sub in domain.subtasks:
        pools = [[p.default] if p.default is not None else
                 [o for o in objects if any(o in classes.get(c, ()) for c in p.classes)] for p in sub.params]
        for values in product(*pools):
            choices.append((sub, dict(zip((p.name for p in sub.params), values, strict=False))))
    frontier = deque([(frozenset(init.items()), None, ())])
    seen = {frontier[0][0]}
    while frontier:
        state, last, plan = frontier.popleft()
        counts = dict(state)
        if plan and all(_holds(counts, lit, goal_binding) for lit in task.goal):
            return list(plan)
        if len(plan) >= max_depth:
            continue
        for sub, binding in choices:
            ok_edge = sub.name in starts if last is None else (last, sub.name) in domain.edge_set
            if not ok_edge or not all(_holds(counts, lit, binding) for lit in sub.pre):
                continue
            nxt = frozenset(_apply(counts, sub, binding).items())
            if nxt in seen:
                continue
            seen.add(nxt)
            if len(seen) > max_states:
                return None
            frontier.append((nxt, sub.name, (*plan, (sub.name, tuple(binding[p.name] for p in sub.params)))))
    return None


def _pick(domain: Domain, classes: Sequence[str], rng: random.Random, taken: set[str]) -> str | None:
    members = sorted({m for c in classes for m in domain.metaclass_by_name[c].members
                      if not any(m.endswith(s) for s in domain.derived_suffixes)} - taken)
    return rng.choice(members) if members else None


def _short_step(domain: Domain, name: str, args: tuple[str, ...]) -> str:
    sub = domain.subtask_by_name[name]
    return f"{name}({', '.join(args)})" if sub.params else f"{name}()"


_EXAMPLE_CACHE: dict[int, tuple[Domain, tuple[dict, ...]]] = {}


def _examples(domain: Domain) -> tuple[dict, ...]:
    hit = _EXAMPLE_CACHE.get(id(domain))
    if hit is not None and hit[0] is domain:
        return hit[1]
    out = []
    for task in domain.tasks:
        if sum(lit.count for lit in task.goal) > 3:  # a worked example should be short; long ones need deep search
            continue
        rng = random.Random(task.name)
        args: dict[str, str] = {}
        for p in task.params:
            value = p.default or _pick(domain, p.classes, rng, set(args.values()))
            if value is None:
                break
            args[p.name] = value
        else:
            extra = {p.default for s in domain.subtasks for p in s.params if p.default}
            objects = sorted(set(args.values()) | extra)
            plan = shortest_plan(domain, task, args, objects, max_states=3_000)
            if plan is None or not task.templates:
                continue
            used = {a for _, step_args in plan for a in step_args} | set(args.values())
            env = {c: sorted(o for o in used if o in domain.metaclass_by_name[c].members)
                   for c in plan_classes(domain)}
            steps = [_short_step(domain, n, a) for n, a in plan]
            answer = "<think></think><answer>" + json.dumps({"high_level": steps}) + "</answer>"
            out.append({"task": task.name, "instruction": say(task.templates[0], args), "objects": env,
                        "answer": answer, "steps": steps})
    _EXAMPLE_CACHE[id(domain)] = (domain, tuple(out))
    return tuple(out)


def domain_examples(domain: Domain) -> list[dict]:
    """One worked example per task type, planned by search over the domain (no dataset needed)."""
    return [dict(e) for e in _examples(domain)]


def default_example(domain: Domain) -> dict | None:
    """The one-shot example of the task-graph prompt: the domain example using the most distinct subtasks."""
    exs = domain_examples(domain)
    if not exs:
        return None
    return max(exs, key=lambda e: (len({s.split("(")[0] for s in e["steps"]}), len(e["steps"])))


# ---------------------------------------------------------------- templates

_ENV_BLOCK = """Environment objects:
{%- for cls, names in objects.items() %}
{{ cls }}: {{ names | join(", ") if names else "(none)" }}
{%- endfor %}
Instruction: {{ instruction }}
"""

_EXAMPLES_BLOCK = """{% for ex in examples %}
Example {{ loop.index }}:
{%- for cls, names in ex.objects.items() if names %}
{{ cls }}: {{ names | join(", ") }}
{%- endfor %}
Instruction: {{ ex.instruction }}
{{ ex.answer }}
{% endfor %}"""


def _lines(title: str, lines: Sequence[str]) -> str:
    return title + "\n" + "\n".join(lines) + "\n"


def _rules(domain: Domain, graph: bool) -> list[str]:
    classes = ", ".join(plan_classes(domain))
    rules = []
    if graph:
        label = {s.name: s.label for s in domain.subtasks}
        rules.append("The first subtask must be one of " + ", ".join(label[n] for n in domain.start_subtasks) + ".")
        rules.append("Each next subtask must be a successor of the previous one in the task graph.")
    rules.append(f"Use only objects from the environment lists, each where its class ({classes}) is allowed.")
    if _defaults_rule(domain):
        rules.append(_defaults_rule(domain))
    return [f"{i}. {r}" for i, r in enumerate(rules, 1)]


def _escape(text: str) -> str:
    return text.replace("{{", "{ {").replace("{%", "{ %").replace("{#", "{ #")


COMPACT_HEADER = "Plan the instruction as {domain} task-graph subtasks."


def prompt_template(domain: Domain, strategy: str = "task_graph") -> str:
    """The jinja2 template text of a strategy's prompt, with the domain-static parts filled in.

    `compact` is the trained planner's prompt (~100 tokens): one header line naming the domain, the scene's
    objects per meta-class and the instruction. The task graph is learnt in training, not restated per call.
    `compact_rag` is `compact` with the most similar solved tasks (instruction and answer) before the
    instruction, retrieved from the planner's training rows."""
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown prompting strategy {strategy!r}; choose from {', '.join(STRATEGIES)}")
    if strategy == "compact":
        return _escape(COMPACT_HEADER.format(domain=domain.name)) + "\n" + _ENV_BLOCK.split("\n", 1)[1]
    if strategy == "compact_rag":  # the scene first (a prefix every prompt of one scene shares), then the examples
        objects, instruction = _ENV_BLOCK.split("\n", 1)[1].rsplit("Instruction:", 1)
        return (_escape(COMPACT_HEADER.format(domain=domain.name)) + "\n" + objects.rstrip("\n") + "\n"
                + "Similar solved tasks:" + _EXAMPLES_BLOCK.rstrip("\n") + "\nInstruction:" + instruction)
    graph = strategy == "task_graph"
    parts = [_escape(role_text(domain)), ""]
    parts.append(_escape(_lines("Meta-classes:", class_lines(domain))))
    if graph:
        parts.append(_escape(_lines("Subtasks (task-graph nodes):", node_lines(domain))))
        parts.append(_escape(_lines("Task graph (X → Y: Y may directly follow X):", edge_lines(domain))))
    else:
        parts.append(_escape(_lines("Subtasks:", action_lines(domain))))
    parts.append(_escape(_lines("Rules:", _rules(domain, graph))))
    think = "step-by-step reasoning: what must be held, heated, cooled, cleaned or placed, in which order" \
        if strategy == "cot" else "short reasoning"
    parts.append(_escape("Answer in exactly this format:\n" + OUTPUT_FORMAT.replace("reasoning", think)) + "\n")
    if strategy in ("task_graph", "few_shot"):
        parts.append(_EXAMPLES_BLOCK)
    elif strategy == "rag":
        parts.append("Similar solved tasks:" + _EXAMPLES_BLOCK)
    if strategy == "cot":
        parts.append("Think step by step inside <think>, then give the plan inside <answer>.\n")
    parts.append(_ENV_BLOCK)
    return "\n".join(p.rstrip("\n") + "\n" if p else "" for p in parts).replace("\n\n\n", "\n\n")


CORRECTION_TEMPLATE = """{{ base }}
Your previous answer:
{{ previous }}

A verifier found these problems:
{%- for msg in feedback %}
- {{ msg }}
{%- endfor %}
Write the corrected plan in the same format.
"""


def correction_template(domain: Domain) -> str:
    return CORRECTION_TEMPLATE


def render(template: str, **context) -> str:
    """Render a template text with jinja2 (missing slots are an error)."""
    return _compiled(template).render(**context)


@functools.lru_cache(maxsize=64)
def _compiled(template: str) -> jinja2.Template:
    """A template text compiled once (prompts are rendered per row: compiling dominated building a dataset)."""
    return _ENV.from_string(template)


def default_context(domain: Domain, strategy: str) -> dict:
    """Examples a strategy uses when the caller supplies none: the domain's one-shot / per-task examples."""
    if strategy == "task_graph":
        ex = default_example(domain)
        return {"examples": [ex] if ex else []}
    if strategy in ("few_shot", "rag", "compact_rag"):
        return {"examples": domain_examples(domain)[:3]}
    return {"examples": []}
