"""reward_spec.json: the reward spec of gtdomain.rewards, written atomically."""

from __future__ import annotations

import json
from pathlib import Path

from compiler.atomic import write_file
from gtdomain.ir import Domain
from gtdomain.rewards import REWARD_SPEC_FILE, reward_spec


def write_reward_files(domain: Domain, out_dir: str | Path) -> list[str]:
    """Write reward_spec.json into `out_dir` atomically (temp file + rename); return the names written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_file(out / REWARD_SPEC_FILE, json.dumps(reward_spec(domain), indent=2, sort_keys=True) + "\n")
    return [REWARD_SPEC_FILE]
