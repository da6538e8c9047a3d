"""Read ALFRED's object classes and affordances from alfworld's gen/constants.py (as data) into JSON.

Usage: python scripts/extract_alfred_classes.py [path/to/constants.py] > domains/data/alfred_classes.json
The constants file is parsed with `ast` and only literal assignments are evaluated; nothing is imported.
"""

from __future__ import annotations

import ast
import importlib.util
import json
import sys
from pathlib import Path

WANTED = ("OBJECTS", "MOVABLE_RECEPTACLES", "VAL_RECEPTACLE_OBJECTS", "VAL_ACTION_OBJECTS",
          "OPENABLE_CLASS_LIST", "GOALS")


def literal_assignments(path: Path) -> dict[str, object]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out: dict[str, object] = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            name = node.targets[0].id
            if name in WANTED:
                try:
                    out[name] = ast.literal_eval(node.value)
                except ValueError:
                    pass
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
        "spec_targets": spec_targets,
        "openable": sorted(c["OPENABLE_CLASS_LIST"]),
        "affordances": actions,
        "receptacle_objects": recep_objects,
        "task_types": c["GOALS"],
    }
    json.dump(data, sys.stdout, indent=1, sort_keys=False)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
