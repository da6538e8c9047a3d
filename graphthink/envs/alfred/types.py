"""Value types of the ALFRED world's interface: low-level actions, feedback, observations, goal reports."""

from __future__ import annotations

from dataclasses import dataclass, field

# Low-level action names (ALFRED's interaction actions plus navigation).
GOTO, PICKUP, PUT, OPEN, CLOSE = "GotoLocation", "PickupObject", "PutObject", "OpenObject", "CloseObject"
TOGGLE_ON, TOGGLE_OFF, SLICE = "ToggleObjectOn", "ToggleObjectOff", "SliceObject"
# AI2-THOR interactions that ALFRED does not use (domains/alfred_novel.gt).
BREAK, FILL, EMPTY, THROW = "BreakObject", "FillObjectWithLiquid", "EmptyLiquidFromObject", "ThrowObject"
DIRTY, COOK, USE_UP, DROP, PUSH = "DirtyObject", "CookObject", "UseUpObject", "DropHandObject", "PushObject"
NOVEL_ACTIONS = (BREAK, FILL, EMPTY, THROW, DIRTY, COOK, USE_UP, DROP, PUSH)
ACTIONS = (GOTO, PICKUP, PUT, OPEN, CLOSE, TOGGLE_ON, TOGGLE_OFF, SLICE, *NOVEL_ACTIONS)

# Error kinds of a failed low-level action.
PRECONDITION = "precondition"  # a state requirement is missing: not holding it, hand full, closed, no knife
AFFORDANCE = "affordance"  # the thing cannot do that: not pickupable, not sliceable, cannot contain it
NOT_VISIBLE = "not_visible"  # it exists in the scene, but not here / not visible now
HALLUCINATION = "hallucination"  # no such object or type in the scene
INVALID = "invalid"  # malformed action (unknown action, wrong argument count)
ERROR_KINDS = (PRECONDITION, AFFORDANCE, NOT_VISIBLE, HALLUCINATION, INVALID)


@dataclass(frozen=True)
class Action:
    """One low-level action. `target`/`receptacle` are instance ids ("Apple|1") or, where allowed, types."""

    name: str
    target: str
    receptacle: str | None = None

    def text(self) -> str:
        return f"{self.name}({self.target}{', ' + self.receptacle if self.receptacle else ''})"


@dataclass(frozen=True)
class Seen:
    """A detection: instance `id` of `type`, reported inside/on `parent` (None: held, or standing free)."""

    id: str
    type: str
    parent: str | None


@dataclass(frozen=True)
class Observation:
    """What the agent perceives: its location, the receptacles and devices there, the visible objects."""

    location: int
    receptacles: tuple[str, ...]  # receptacle instances at this location
    devices: tuple[str, ...]
    closed: tuple[str, ...]  # the closed ones among `receptacles`
    objects: tuple[Seen, ...]  # visible objects (subject to perception noise)
    holding: str | None


@dataclass(frozen=True)
class Feedback:
    """The result of one low-level action. `error` is "" on success, else one of ERROR_KINDS."""

    action: Action
    ok: bool
    message: str
    error: str = ""
    cost: int = 1  # navigation grid steps for GotoLocation, 1 for an interaction
    changes: tuple[tuple[str, str], ...] = ()  # state changes inferred, e.g. ("hot", "Apple|1")
    location: int = 0  # where the agent is after the action
    parent: str | None = None  # PickupObject: where the object was taken from; PutObject: where it went
    subject: str | None = None  # the instance acted on (a type in the action resolved to the one in view)


@dataclass(frozen=True)
class ConditionResult:
    """One goal condition at instance level; `instances` are the ones that satisfy it (or the best try)."""

    text: str
    satisfied: bool
    instances: tuple[str, ...] = ()


@dataclass(frozen=True)
class GoalReport:
    """Instance-level goal check: every condition (a `* 2` literal counts as two) and the best assignment."""

    conditions: tuple[ConditionResult, ...]
    assignment: dict[str, str] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return all(c.satisfied for c in self.conditions)

    @property
    def satisfied(self) -> int:
        return sum(c.satisfied for c in self.conditions)

    @property
    def gc(self) -> float:
        """ALFRED's goal-condition rate: satisfied / total conditions."""
        return self.satisfied / len(self.conditions) if self.conditions else 1.0
