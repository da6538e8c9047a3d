"""The reward spec: the compiled domain's facts the GRPO rewards read (paper 3.1.3); gtc writes it as reward_spec.json.

The spec is plain JSON so any trainer can score plans without the compiler: per subtask its parameters'
meta-classes and defaults, the task graph's edge list, per task type its critical subtasks, and the policies
that fix the corner cases the paper leaves open (weights, unions, empty plans). graphthink.rewards builds its
fast scorer from exactly this dict.
"""

from __future__ import annotations

from gtdomain.ir import Domain, Term

REWARD_SPEC_VERSION = "1.0"
REWARD_SPEC_FILE = "reward_spec.json"

# The policies, spelled out so the runtime and the docs cannot drift apart.
POLICIES = {
    "fmt": "1.0 if <think>...</think><answer>...</answer> holds (the plan contract's regex) and the answer is a "
           "JSON object with the key high_level; 0.5 if only the XML holds; else 0.0",
    "node_weights": "renormalised_present: w_c = 1/k for each of the k meta-classes that occur in the plan, 0 else",
    "node_object_class": "an object takes the meta-class of the parameter it fills; for a union (obj|mov) the first "
                         "class of the union whose environment list holds it, else the first whose domain members "
                         "hold it, else the union's first class",
    "node_objects": "the set of (class, object) pairs of the plan's known subtasks, default arguments filled",
    "node_empty": "0.0 when the plan names no object",
    "edge_empty": "0.0 for an empty plan; a one-step plan scores 1.0 iff its step is a node",
    "edge_node": "a step is a node when it names a subtask with an admissible number of arguments",
    "inst": "1.0 if the canonical plan equals the canonical GT plan; else 0.5 if every critical step is matched "
            "by some plan step ('_' and omitted arguments match anything); else 0.0",
}


def _term(t: Term) -> str:
    """A critical-step argument: a task parameter name, a constant, or '_' (anything)."""
    if t.kind == "any":
        return "_"
    return t.value + t.suffix if t.kind == "const" else ("$" + t.value + (f"+{t.suffix}" if t.suffix else ""))


def reward_spec(domain: Domain) -> dict:
    """The JSON-serialisable reward spec of a compiled domain."""
    used = [c.name for c in domain.metaclasses if any(c.name in p.classes for s in domain.subtasks for p in s.params)]
    return {
        "reward_spec_version": REWARD_SPEC_VERSION,
        "domain": domain.name,
        "compiler_version": domain.compiler_version,
        "components": ["fmt", "node", "edge", "inst"],
        "metaclasses": {c.name: list(c.members) for c in domain.metaclasses},
        "node_classes": used,
        "subtasks": {
            s.name: {"params": [{"name": p.name, "classes": list(p.classes), "default": p.default} for p in s.params]}
            for s in domain.subtasks
        },
        "edges": sorted([e.source, e.target] for e in domain.edges),
        "tasks": {
            t.name: {
                "params": [{"name": p.name, "classes": list(p.classes), "default": p.default} for p in t.params],
                "critical": [{"subtask": c.subtask, "args": [_term(a) for a in c.args]} for c in t.critical],
            }
            for t in domain.tasks
        },
        "weights": {"policy": "renormalised_present", "classes": used},
        "policies": POLICIES,
    }
