"""The layout: gtdomain (the IR and what is produced from it) under both gtc and the runtime, and one way from a
compiled domain to the runtime's prompts, grammars and reward specs."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

from compiler.build import build
from graphthink.domain import load_domain
from graphthink.planner.prompting import PromptBuilder
from gtdomain.decoding import plan_grammar
from gtdomain.prompts import prompt_template
from gtdomain.rewards import reward_spec

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "tests" / "fixtures"


def _imports(package: str) -> set[tuple[str, str]]:
    """(file, imported module) for every import in a package's sources, lazy imports included."""
    out = set()
    for path in (ROOT / package).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module and not node.level:
                out.add((str(path.relative_to(ROOT)), node.module))
            elif isinstance(node, ast.Import):
                out.update((str(path.relative_to(ROOT)), a.name) for a in node.names)
    return out


def _top(module: str) -> str:
    return module.split(".")[0]


def test_the_runtime_never_imports_the_compilers_backends():
    assert [(f, m) for f, m in _imports("graphthink") if m.startswith("compiler.backends")] == []


def test_the_compiler_never_imports_the_runtime_and_gtdomain_neither():
    assert [(f, m) for f, m in _imports("compiler") if _top(m) == "graphthink"] == []
    assert [(f, m) for f, m in _imports("gtdomain") if _top(m) in ("graphthink", "compiler")] == []


def test_a_build_loads_no_runtime_module(tmp_path):
    code = ("import sys; from compiler import compile_file; from compiler.build import build; "
            f"build(compile_file('domains/alfred.gt'), __import__('pathlib').Path({str(tmp_path / 'b')!r})); "
            "sys.exit(any(m.split('.')[0] == 'graphthink' for m in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT, timeout=120).returncode == 0


def test_gtc_suggest_loads_the_runtime_only_to_decode():
    """`gtc suggest` decodes on the runtime's backend, imported by name when it suggests: loading the CLI and
    the suggest module loads no runtime module, and the name it imports is the planner's backends module."""
    code = ("import sys; import compiler.cli, compiler.suggest; "
            "sys.exit(any(m.split('.')[0] == 'graphthink' for m in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT, timeout=120).returncode == 0
    from compiler.suggest import RUNTIME_BACKENDS
    from graphthink.planner import backends

    assert backends.__name__ == RUNTIME_BACKENDS and callable(backends.make_backend)


@pytest.fixture(scope="module")
def three_ways(tmp_path_factory):
    """The ALFRED domain loaded from its .gt file, from gtc's build directory and from the build's IR JSON."""
    out = tmp_path_factory.mktemp("build") / "alfred"
    build(load_domain(ROOT / "domains" / "alfred.gt"), out)
    return out, [load_domain(ROOT / "domains" / "alfred.gt"), load_domain(out), load_domain(out / "domain.json")]


def test_prompts_grammars_and_reward_specs_agree_however_the_domain_was_loaded(three_ways):
    out, domains = three_ways
    row = json.loads((FIXTURES / "alfred_prompts.json").read_text(encoding="utf-8"))[0]
    env = row["env_objects"]
    for strategy in ("compact", "task_graph", "few_shot"):
        prompts = {PromptBuilder(d, strategy).build(row["instruction"], env) for d in domains}
        assert len(prompts) == 1, strategy
    assert len({plan_grammar(d, env, max_steps=6) for d in domains}) == 1
    assert len({json.dumps(reward_spec(d), sort_keys=True) for d in domains}) == 1
    domain = domains[0]
    assert (out / "prompts" / "compact.j2").read_text(encoding="utf-8") == prompt_template(domain, "compact")
    assert json.loads((out / "reward_spec.json").read_text(encoding="utf-8")) == reward_spec(domain)
    everything = {m.name: list(m.members) for m in domain.metaclasses}
    assert (out / "decoding" / "plan_all_objects.ebnf").read_text(encoding="utf-8") == plan_grammar(domain, everything)


def test_the_trained_planners_prompt_is_unchanged(alfred_domain):
    """Rows of data/generated/alfred_train.jsonl rendered before gtdomain took the prompts over (the shipped
    planner was trained on this text)."""
    for row in json.loads((FIXTURES / "alfred_prompts.json").read_text(encoding="utf-8")):
        built = PromptBuilder(alfred_domain, row["strategy"]).build(row["instruction"], row["env_objects"])
        assert built == row["prompt"], row["id"]
