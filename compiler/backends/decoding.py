"""decoding/: the decoding spec of gtdomain.decoding and the plan grammar over every meta-class member."""

from __future__ import annotations

import json
from pathlib import Path

from gtdomain.decoding import decoding_spec, plan_grammar
from gtdomain.ir import Domain


def write_decoding_files(domain: Domain, out_dir: Path) -> list[str]:
    """decoding/spec.json and decoding/plan_all_objects.ebnf (the grammar over every meta-class member)."""
    out = Path(out_dir) / "decoding"
    out.mkdir(parents=True, exist_ok=True)
    (out / "spec.json").write_text(json.dumps(decoding_spec(domain), indent=1), encoding="utf-8")
    everything = {m.name: list(m.members) for m in domain.metaclasses}
    (out / "plan_all_objects.ebnf").write_text(plan_grammar(domain, everything), encoding="utf-8")
    return ["decoding/spec.json", "decoding/plan_all_objects.ebnf"]
