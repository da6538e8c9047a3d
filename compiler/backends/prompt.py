"""prompts/: the prompt templates of gtdomain.prompts, one file per strategy, and the domain's worked examples."""

from __future__ import annotations

import json
from pathlib import Path

from gtdomain.ir import Domain
from gtdomain.prompts import STRATEGIES, correction_template, domain_examples, prompt_template


def write_prompt_files(domain: Domain, out_dir: Path) -> list[str]:
    """Write prompts/<strategy>.j2, prompts/correction.j2 and prompts/examples.json into a build dir."""
    out = Path(out_dir) / "prompts"
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for strategy in STRATEGIES:
        (out / f"{strategy}.j2").write_text(prompt_template(domain, strategy), encoding="utf-8")
        files.append(f"prompts/{strategy}.j2")
    (out / "correction.j2").write_text(correction_template(domain), encoding="utf-8")
    (out / "examples.json").write_text(json.dumps(domain_examples(domain), indent=1), encoding="utf-8")
    return [*files, "prompts/correction.j2", "prompts/examples.json"]
