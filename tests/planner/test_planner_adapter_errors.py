"""A missing, truncated or mismatched adapter / model directory: one line naming the file and the command that
rebuilds it, a non-zero exit, no traceback."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from graphthink.models import PLANNER_DIR, REBUILD, ModelError, planner_path

pytestmark = pytest.mark.skipif(not (PLANNER_DIR / "adapter_config.json").is_file(),
                                reason="the trained planner is not in models/ (scripts/train_planner.sh)")


def _copy(tmp_path: Path) -> Path:
    dest = tmp_path / "adapter"
    shutil.copytree(PLANNER_DIR, dest)
    return dest


def _plan(model: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "graphthink.cli", "plan", "--instruction", "Put an apple on the counter top.",
           "--objects", "Apple,CounterTop", "--model", model, "--max-iterations", "1", "--json"]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600)


def test_missing_directory_names_it(tmp_path):
    with pytest.raises(ModelError, match="no such model directory"):
        planner_path(str(tmp_path / "nowhere"))


def test_missing_weights_file_names_the_file(tmp_path):
    dest = _copy(tmp_path)
    (dest / "adapter_model.safetensors").unlink()
    with pytest.raises(ModelError, match=r"adapter_model\.safetensors: missing"):
        planner_path(str(dest))


def test_bad_adapter_config_names_the_file(tmp_path):
    dest = _copy(tmp_path)
    (dest / "adapter_config.json").write_text("{not json", encoding="utf-8")
    with pytest.raises(ModelError, match=r"adapter_config\.json: unreadable"):
        planner_path(str(dest))


def test_the_shipped_planner_points_at_its_rebuild_command(tmp_path, monkeypatch):
    monkeypatch.setattr("graphthink.models.PLANNER_DIR", tmp_path / "gone")
    with pytest.raises(ModelError, match=REBUILD.replace(".", r"\.")):
        planner_path(None)


@pytest.mark.slow
@pytest.mark.parametrize("damage", ["truncated", "mismatched"])
def test_cli_one_line_for_a_damaged_adapter(tmp_path, damage):
    dest = _copy(tmp_path)
    weights = dest / "adapter_model.safetensors"
    if damage == "truncated":
        weights.write_bytes(weights.read_bytes()[: weights.stat().st_size // 3])
    else:  # a LoRA of another rank: the tensors no longer fit the config
        config = json.loads((dest / "adapter_config.json").read_text())
        config["r"] = config["r"] * 2
        (dest / "adapter_config.json").write_text(json.dumps(config))
    proc = _plan(str(dest))
    assert proc.returncode != 0
    lines = [x for x in proc.stderr.strip().splitlines() if "error" in x]
    assert len(lines) == 1 and "adapter_model.safetensors" in lines[0] and REBUILD not in proc.stdout
    assert "Traceback" not in proc.stderr
