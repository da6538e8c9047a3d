"""VirtualHome node states as the domain's unary predicates (`ON` is `is_on(x)`, `CLOSED` is `not opened(x)`)."""

from __future__ import annotations

STATE_PREDICATES: dict[str, tuple[str, bool]] = {
    "ON": ("is_on", True), "OFF": ("is_on", False), "OPEN": ("opened", True), "CLOSED": ("opened", False),
    "PLUGGED_IN": ("plugged", True), "PLUGGED_OUT": ("plugged", False), "CLEAN": ("clean", True)}
STATE_OF: dict[tuple[str, bool], str] = {v: k for k, v in STATE_PREDICATES.items()}
