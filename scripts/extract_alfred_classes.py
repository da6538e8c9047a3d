"""Read ALFRED's object classes and affordances from alfworld's gen/constants.py (as data) into JSON.

Usage: python scripts/extract_alfred_classes.py [path/to/constants.py] > domains/data/alfred_classes.json
The constants file is parsed with `ast` and only literal assignments are evaluated; nothing is imported.
"""

from __future__ import annotations

import ast
import contextlib
import importlib.util
import json
import sys
from pathlib import Path

WANTED = ("OBJECTS", "MOVABLE_RECEPTACLES", "VAL_RECEPTACLE_OBJECTS", "VAL_ACTION_OBJECTS",
          "OPENABLE_CLASS_LIST", "GOALS")
SCENES = ("TRAIN_SCENE_NUMBERS", "TEST_SCENE_NUMBERS")


def _range_list(node: ast.expr) -> list[int] | None:
    """`list(range(a, b))` -> [a, ..., b-1] (the only non-literal form the scene lists use)."""
    if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "list"
            and len(node.args) == 1 and isinstance(node.args[0], ast.Call)
            and isinstance(node.args[0].func, ast.Name) and node.args[0].func.id == "range"):
        return list(range(*(ast.literal_eval(a) for a in node.args[0].args)))
    return None


def literal_assignments(path: Path) -> dict[str, object]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out: dict[str, object] = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            name = node.targets[0].id
            if name in SCENES:
                out[name] = _range_list(node.value) or []
            if name in WANTED:
                with contextlib.suppress(ValueError):
                    out[name] = ast.literal_eval(node.value)
        elif (isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Subscript)
              and isinstance(node.targets[0].value, ast.Name) and node.targets[0].value.id in out):
            # `VAL_RECEPTACLE_OBJECTS['DiningTable'] = VAL_RECEPTACLE_OBJECTS['TableTop']`
            table = out[node.targets[0].value.id]
            src = node.value
            if isinstance(src, ast.Subscript) and isinstance(src.value, ast.Name) and src.value.id in out:
                table[ast.literal_eval(node.targets[0].slice)] = out[src.value.id][ast.literal_eval(src.slice)]  # type: ignore[index]
        elif (isinstance(node, ast.Expr) and isinstance(node.value, ast.Call)
              and isinstance(node.value.func, ast.Attribute) and node.value.func.attr == "extend"
              and isinstance(node.value.func.value, ast.Name) and node.value.func.value.id in SCENES):
            out[node.value.func.value.id].extend(_range_list(node.value.args[0]) or [])  # type: ignore[union-attr]
        elif isinstance(node, ast.Delete):  # `del VAL_RECEPTACLE_OBJECTS['TableTop']`
            for t in node.targets:
                if isinstance(t, ast.Subscript) and isinstance(t.value, ast.Name) and t.value.id in out:
                    key = ast.literal_eval(t.slice)
                    out[t.value.id].pop(key, None)  # type: ignore[union-attr]
    return out


def main() -> None:
    if len(sys.argv) > 1:
        path = Path(sys.argv[1])
    else:
        spec = importlib.util.find_spec("alfworld")
        assert spec and spec.submodule_search_locations, "alfworld is not installed"
        path = Path(next(iter(spec.submodule_search_locations))) / "gen" / "constants.py"
    c = literal_assignments(path)
    movable = sorted(c["MOVABLE_RECEPTACLES"])
    recep_objects = {k: sorted(v) for k, v in c["VAL_RECEPTACLE_OBJECTS"].items()}
    pickupable = sorted({o for objs in recep_objects.values() for o in objs} - set(movable))
    receptacles = sorted(set(recep_objects) - set(movable))
    actions = {k: sorted(v) for k, v in c["VAL_ACTION_OBJECTS"].items()}
    spec_targets = {"heat": ["Microwave"], "cool": ["Fridge"], "clean": ["SinkBasin", "BathtubBasin"],
                    "toggle": actions["Toggleable"]}
    data = {
        "source": "alfworld/gen/constants.py",
        "pickupable": pickupable,
        "movable": movable,
        "receptacles": receptacles,
        "spec": sorted({x for v in spec_targets.values() for x in v}),
        # What Heat/Cool/CleanObject take: ALFRED's VAL_ACTION_OBJECTS, movable receptacles (Mug, Pan, ...) included.
        "heatable": actions["Heatable"],
        "coolable": actions["Coolable"],
        "cleanable": actions["Cleanable"],
        "spec_targets": spec_targets,
        "openable": sorted(c["OPENABLE_CLASS_LIST"]),
        "affordances": actions,
        "receptacle_objects": recep_objects,
        "task_types": c["GOALS"],
        "train_scenes": c["TRAIN_SCENE_NUMBERS"],
        "test_scenes": c["TEST_SCENE_NUMBERS"],
    }
    json.dump(data, sys.stdout, indent=1, sort_keys=False)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
