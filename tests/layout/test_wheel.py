"""The wheel: built from the repository, installed into a fresh venv outside it, where gtc compiles a shipped
domain and graphthink plans with the build (domains, their data and the grammar come from the package)."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _run(cmd: list[str], cwd: Path, env: dict[str, str], timeout: int = 600) -> subprocess.CompletedProcess:
    out = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert out.returncode in (0, 1), f"{cmd[:3]} exited {out.returncode}:\n{out.stdout}\n{out.stderr}"
    return out


@pytest.mark.slow  # ~3 min, more on a busy machine (the model load; ~1 min pip fetching hatchling to build)
def test_the_installed_wheel_compiles_a_shipped_domain_and_plans_with_it(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env.update(HF_HUB_OFFLINE="1", TRANSFORMERS_OFFLINE="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    wheels = tmp_path / "wheels"
    # hatchling (the dev extra) builds in this interpreter; without it pip fetches it into an isolated build env
    offline = ["--no-build-isolation"] if importlib.util.find_spec("hatchling") else []
    _run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", *offline, "-w", str(wheels), str(ROOT)],
         tmp_path, env)
    (wheel,) = wheels.glob("graphthink-*.whl")
    target = tmp_path / "venv"
    venv.create(target, with_pip=False)
    py = target / "bin" / "python"
    site = Path(subprocess.check_output([py, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                                        text=True).strip())
    # The dependencies (torch, transformers, lark, ...) come from this interpreter's site-packages, added as a
    # plain path: its .pth files (the editable install pointing at a checkout) are not processed.
    (site / "deps.pth").write_text(sysconfig.get_path("purelib") + "\n", encoding="utf-8")
    assert _run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q", "--no-deps", "--no-index",
                 str(wheel)], tmp_path, env).returncode == 0
    where = _run([str(py), "-c", "import compiler, gtdomain, graphthink, graphthink.domain as d; "
                  "print(compiler.__file__, gtdomain.__file__, graphthink.__file__, d.DEFAULT_DOMAIN)"],
                 tmp_path, env).stdout.split()
    assert len(where) == 4 and all(p.startswith(str(site)) for p in where), where
    shipped = Path(where[3])
    assert shipped.name == "alfred.gt" and (shipped.parent / "data" / "alfred_classes.json").is_file()

    built = _run([str(target / "bin" / "gtc"), "compile", str(shipped), "-o", "build/alfred"], tmp_path, env)
    assert built.returncode == 0, built.stderr
    assert (tmp_path / "build" / "alfred" / "domain.json").is_file()
    planned = _run([str(target / "bin" / "graphthink"), "plan", "--domain", "build/alfred", "--model", "base",
                    "--instruction", "Put an apple on the counter top", "--objects", "Apple,CounterTop",
                    "--no-verify", "--max-new-tokens", "8", "--json"], tmp_path, env)
    answer = json.loads(planned.stdout)
    assert isinstance(answer["plan"], list) and "errors" in answer, planned.stdout
