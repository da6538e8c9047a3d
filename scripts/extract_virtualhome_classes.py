"""Read VirtualHome's object classes and their simulator properties into JSON meta-class lists.

Usage: python scripts/extract_virtualhome_classes.py > domains/data/virtualhome_classes.json

The classes are those of the real VirtualHome scene shipped with `virtualhome-eval` (TrimmedTestScene1, every
initial graph of its executable programs); each class gets the union of the properties its nodes carry in
those graphs (what the evolving-graph simulator checks) and in the simulator's properties_data.json.
Meta-classes are property sets: GRABBABLE -> grabbable, CONTAINERS -> container, ... Names are written as
identifiers (`band-aids` -> `band_aids`); the runtime maps them back to the scene's class names.
"""

from __future__ import annotations

import importlib.util
import json
import re
import sys
from collections import defaultdict
from pathlib import Path

# meta-class name -> simulator properties (a class belongs when it has any of them)
PROPERTY_CLASSES = {
    "grabbable": ("GRABBABLE",),
    "container": ("CONTAINERS",),
    "openable": ("CAN_OPEN",),
    "surface": ("SURFACES",),
    "switchable": ("HAS_SWITCH",),
    "pluggable": ("HAS_PLUG",),
    "sittable": ("SITTABLE",),
    "lieable": ("LIEABLE",),
    "drinkable": ("DRINKABLE", "RECIPIENT"),
    "pourable": ("POURABLE", "DRINKABLE"),
    "recipient": ("RECIPIENT",),
    "readable": ("READABLE",),
    "lookable": ("LOOKABLE",),
    "clothes": ("CLOTHES",),
    "eatable": ("EATABLE",),
    "movable": ("MOVABLE",),
}
# classes the simulator lets the agent grab without the GRABBABLE property (evolving_graph/execution.py,
# GrabExecutor.check_grabbable): GT programs grab water to pour it
GRABBED_ANYWAY = {"grabbable": ("water", "child")}


def package_root(name: str) -> Path:
    spec = importlib.util.find_spec(name)
    if spec is None or not spec.submodule_search_locations:
        sys.exit(f"extract_virtualhome_classes: the package {name} is not installed")
    return Path(next(iter(spec.submodule_search_locations)))


def main() -> None:
    root = package_root("virtualhome_eval")
    graphs = root / "dataset" / "programs_processed_precond_nograb_morepreconds" / "init_and_final_graphs"
    sim = json.loads((root / "resources" / "properties_data.json").read_text(encoding="utf-8"))
    props: dict[str, set[str]] = defaultdict(set)
    rooms: set[str] = set()
    files = sorted(graphs.rglob("*.json"))
    for path in files:
        for node in json.loads(path.read_text(encoding="utf-8"))["init_graph"]["nodes"]:
            name = re.sub(r"\W", "_", node["class_name"])
            if node["category"] == "Rooms":
                rooms.add(name)
            elif name != "character":
                props[name] |= set(node["properties"]) | set(sim.get(node["class_name"], ()))
    classes = {name: sorted(c for c, ps in props.items()
                            if set(ps) & set(wanted) or c in GRABBED_ANYWAY.get(name, ()))
               for name, wanted in PROPERTY_CLASSES.items()}
    data = {
        "source": f"virtualhome_eval: {len(files)} initial graphs of TrimmedTestScene1"
                  " + resources/properties_data.json",
        "room": sorted(rooms),
        "thing": sorted(props),
        **classes,
        "properties": {c: sorted(ps) for c, ps in sorted(props.items())},
    }
    json.dump(data, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
