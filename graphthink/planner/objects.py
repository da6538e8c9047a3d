"""Environment objects per meta-class (O_env): from a flat list of type names or a JSON file."""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from pathlib import Path

from gtdomain.ir import Domain

MAX_OBJECTS_BYTES = 2**20


class ObjectsError(ValueError):
    """Bad --objects input (message is one line, with the file name where there is one)."""


def split_objects(domain: Domain, names: Iterable[str]) -> dict[str, list[str]]:
    """Sort type names into the domain's meta-classes (a name may be in several); add derived variants
    (`Tomato` -> `TomatoSliced`) that are members of a meta-class. Unknown names are an error."""
    out: dict[str, list[str]] = {m.name: [] for m in domain.metaclasses}
    unknown = []
    for raw in names:
        name = raw.strip()
        if not name:
            continue
        variants = [name] + [name + s for s in domain.derived_suffixes if domain.member_classes(name + s)]
        if not domain.member_classes(name):
            unknown.append(name)
        for v in variants:
            for c in domain.member_classes(v):
                if v not in out[c]:
                    out[c].append(v)
    if unknown:
        raise ObjectsError(f"unknown object type(s) {', '.join(repr(u) for u in unknown)}: "
                           f"not a member of any meta-class of domain {domain.name}")
    return out


def normalize(domain: Domain, env: Mapping[str, Iterable[str]]) -> dict[str, list[str]]:
    """A meta-class mapping as lists (unknown meta-class names are an error)."""
    known = {m.name for m in domain.metaclasses}
    bad = [c for c in env if c not in known]
    if bad:
        raise ObjectsError(f"unknown meta-class(es) {', '.join(map(repr, bad))}; the domain has {', '.join(known)}")
    out: dict[str, list[str]] = {m.name: [] for m in domain.metaclasses}
    wrong = []
    for c, names in env.items():
        out[c] = [str(n) for n in names]
        wrong += [f"{n!r} in {c!r}" for n in out[c] if c not in domain.member_classes(n)]
    if wrong:
        raise ObjectsError(f"unknown object type(s) {', '.join(wrong[:8])}{' ...' if len(wrong) > 8 else ''}: "
                           f"not a member of that meta-class of domain {domain.name}")
    return out


def load_objects(domain: Domain, spec: str) -> dict[str, list[str]]:
    """`Apple,Knife,CounterTop` or a JSON file: {"obj": [...], "rec": [...]} or a flat list of names; a scene
    with no object is an error (the planner would have nothing to plan with)."""
    env = _read_objects(domain, spec)
    if not any(env.values()):
        where = f"{spec}: " if spec.strip() else ""
        raise ObjectsError(f"{where}no scene objects given: name them, e.g. --objects Apple,Knife,CounterTop")
    return env


def _read_objects(domain: Domain, spec: str) -> dict[str, list[str]]:
    path = Path(spec)
    if spec.endswith(".json") or path.is_file():
        if path.is_file() and path.stat().st_size > MAX_OBJECTS_BYTES:
            raise ObjectsError(f"{spec}: larger than {MAX_OBJECTS_BYTES // 2**20} MB (the limit for --objects)")
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except OSError as err:
            raise ObjectsError(f"{spec}: cannot read ({err.strerror})") from None
        except UnicodeDecodeError:
            raise ObjectsError(f"{spec}: not UTF-8 text (a JSON file of object names was expected)") from None
        except json.JSONDecodeError as err:
            raise ObjectsError(f"{spec}:{err.lineno}:{err.colno}: invalid JSON: {err.msg}") from None
        if isinstance(data, list) and all(isinstance(n, str) for n in data):
            return split_objects(domain, data)
        if isinstance(data, dict) and all(isinstance(v, list) for v in data.values()):
            try:
                return normalize(domain, data)
            except ObjectsError as err:
                raise ObjectsError(f"{spec}: {err}") from None
        raise ObjectsError(f"{spec}:1:1: expected a list of names or an object of meta-class -> list of names")
    return split_objects(domain, spec.split(","))
