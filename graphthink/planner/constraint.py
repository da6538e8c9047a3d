"""What constrained decoding may write: the plan grammar (graph-valid plans) and, optionally, a state-aware
step oracle that admits only subtasks whose preconditions hold after the steps written so far.

`PlanConstraint.grammar` is the EBNF of the graph-valid plans (any backend that takes a grammar can use it);
`next_steps(prefix)` returns the step texts that may come next (state-aware decoding, local backends only).
`StepFilter` follows one row's generated text character by character and says whether a token keeps the step
being written inside that set, so the token mask costs a few string operations per candidate token.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from itertools import product

from graphthink.plan import LOOP_BLOCK, Step
from graphthink.semantics import Atom, State, apply, bind, class_members, initial_state, unmet
from gtdomain.ir import Domain

NextSteps = Callable[[tuple[str, ...]], frozenset[str]]
PLAN_OPEN = '{"high_level": ['
# The guard against the loops an undertrained model falls into ("PickUp(cup)", "Put(cup, sink)", ... to the token
# limit): a block of up to LOOP_BLOCK steps (the longest loop graphthink.plan looks for) may occur MAX_REPEATS
# times in a row, and one step MAX_OCCURRENCES times in a plan, not more. No GT plan of the generated ALFRED rows
# (train, composed, long-horizon: a step at most 3 times) or of the VirtualHome test split (3 times) breaks them;
# of the VirtualHome train split, one program switches a light on four times in a row and one has a step five
# times (each with its reordered variant).
MAX_REPEATS = 3
MAX_OCCURRENCES = 4


@dataclass(frozen=True)
class PlanConstraint:
    grammar: str
    next_steps: NextSteps | None = field(default=None, compare=False)

    @property
    def state_aware(self) -> bool:
        return self.next_steps is not None


def _texts(name: str, params, values: tuple[str, ...]) -> list[str]:
    """The step's texts: all arguments, and without each trailing argument that equals its default."""
    out = [f"{name}({', '.join(values)})"]
    n = len(values)
    while n and params[n - 1].default is not None and params[n - 1].default == values[n - 1]:
        n -= 1
        out.append(f"{name}({', '.join(values[:n])})")
    return out


class StateAwareSteps:
    """next_steps for state-aware decoding: successors in the task graph whose objects are in the scene and
    whose preconditions hold in the type-level state after the prefix (states are cached per prefix)."""

    def __init__(self, domain: Domain, env_objects: Mapping[str, Iterable[str]], extra_state: Iterable[Atom] = ()):
        self.domain = domain
        env = {c: sorted(set(v)) for c, v in env_objects.items()}
        # a parameter's pool: the scene's objects of its meta-classes, as semantics.class_members reads them (a
        # scene that lists Apple under obj still has a heatable Apple)
        pools = {s.name: [sorted(class_members(domain, env, p.classes)) for p in s.params] for s in domain.subtasks}
        # every grounding of a subtask, less those with one object in two roles (Put(cup, cup))
        self.groundings = {name: [v for v in product(*pool) if len(set(v)) == len(v)] for name, pool in pools.items()}
        self._states: dict[tuple[str, ...], State | None] = {(): initial_state(domain, env, extra_state)}
        self._next: dict[tuple[str, ...], frozenset[str]] = {}

    def state(self, prefix: tuple[str, ...]) -> State | None:
        """The state after `prefix` (None when a step of it does not bind or apply)."""
        if prefix in self._states:
            return self._states[prefix]
        before = self.state(prefix[:-1])
        step = Step.parse(prefix[-1])
        b = bind(self.domain, step).binding if step is not None else None  # None: unparsable, or does not bind
        after = None if before is None or b is None or unmet(before, b.subtask.pre, b.values) \
            else apply(before, b)
        self._states[prefix] = after
        return after

    def __call__(self, prefix: tuple[str, ...]) -> frozenset[str]:
        hit = self._next.get(prefix)
        if hit is not None:
            return hit
        state = self.state(prefix)
        out: set[str] = set()
        if state is not None:
            last = Step.parse(prefix[-1]) if prefix else None
            names = self.domain.start_subtasks if last is None else self.domain.successors.get(last.action, ())
            for name in names:
                sub = self.domain.subtask_by_name[name]
                for values in self.groundings[name]:
                    binding = dict(zip((p.name for p in sub.params), values, strict=True))
                    if not unmet(state, sub.pre, binding):
                        out.update(_texts(name, sub.params, values))
        self._next[prefix] = frozenset(out - looping_steps(prefix))
        return self._next[prefix]


def looping_steps(prefix: tuple[str, ...], repeats: int = MAX_REPEATS, longest: int = LOOP_BLOCK,
                  occurrences: int = MAX_OCCURRENCES) -> set[str]:
    """The steps that would end `prefix` with a block of steps repeated more than `repeats` times in a row (for
    each block length L, the step that continues an L-periodic tail of (repeats + 1) * L - 1 steps), and the steps
    `prefix` already has `occurrences` times."""
    out = {step for step, n in Counter(prefix).items() if n >= occurrences}
    for size in range(1, longest + 1):
        n = (repeats + 1) * size - 1
        if len(prefix) < n:
            break
        tail = prefix[-n:]
        if all(tail[i] == tail[i - size] for i in range(size, n)):
            out.add(tail[n - size])
    return out


class StepFilter:
    """Tracks one row's answer text and admits a token only when every step it writes or completes is allowed.

    Outside the plan list and between steps the grammar alone decides; inside a step's quotes the text so far
    must be a prefix of an allowed step, and a closing quote must close an allowed step."""

    def __init__(self, next_steps: NextSteps):
        self.next_steps = next_steps
        self.steps: tuple[str, ...] = ()
        self.text = ""  # everything generated so far
        self.current: str | None = None  # the step being written (inside quotes), None outside
        self._allowed = next_steps(())
        self._prefixes = self._prefix_set(self._allowed)

    @staticmethod
    def _prefix_set(allowed: frozenset[str]) -> frozenset[str]:
        return frozenset(s[:i] for s in allowed for i in range(len(s) + 1))

    def _in_list(self, text: str) -> bool:
        return PLAN_OPEN in text

    def admits(self, piece: str) -> bool:
        """Would appending `piece` keep the plan inside the allowed steps? (Does not change the filter.)"""
        text, current = self.text, self.current
        for ch in piece:
            text += ch
            if current is None:
                if ch == '"' and self._in_list(text) and text.rstrip('"').rstrip().endswith(("[", ",")):
                    if not self._allowed:
                        return False
                    current = ""
                continue
            if ch == '"':
                return current in self._allowed
            current += ch
            if current not in self._prefixes:
                return False
        return True

    def forced(self) -> str:
        """Text every allowed step continues the current one with (and its closing quote when only one step is
        left); empty outside a step."""
        if self.current is None:
            return ""
        rests = [s[len(self.current):] for s in self._allowed if s.startswith(self.current)]
        if not rests:
            return ""
        if len(rests) == 1:
            return rests[0] + '"'
        shortest = min(rests, key=len)
        n = next((i for i, ch in enumerate(shortest) if any(r[i] != ch for r in rests)), len(shortest))
        return shortest[:n]

    def accept(self, piece: str) -> None:
        for ch in piece:
            self.text += ch
            if self.current is None:
                if ch == '"' and self._in_list(self.text) and self.text.rstrip('"').rstrip().endswith(("[", ",")):
                    self.current = ""
                continue
            if ch == '"':
                self.steps = (*self.steps, self.current)
                self.current = None
                self._allowed = self.next_steps(self.steps)
                self._prefixes = self._prefix_set(self._allowed)
            else:
                self.current += ch
