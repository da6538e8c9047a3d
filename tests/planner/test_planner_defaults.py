"""The default model follows the domain: VirtualHome's own adapter where one is shipped, the ALFRED planner for
every ALFRED-family domain (no model is loaded here)."""

from __future__ import annotations

from graphthink import models


def test_a_domain_with_its_own_adapter_gets_it(tmp_path, monkeypatch):
    monkeypatch.setattr(models, "PLANNER_DIR", tmp_path / models.PLANNER_NAME)
    assert models.planner_for("virtualhome") is None  # not shipped in this tree: callers fall back
    own = tmp_path / models.DOMAIN_PLANNERS["virtualhome"]
    own.mkdir()
    (own / "adapter_config.json").write_text("{}")
    assert models.planner_for("virtualhome") == str(own)
    for name in ("alfred", "alfred_long", "alfred_novel", "alfred_virtualhome"):
        assert models.planner_for(name) is None  # the ALFRED planner (model None)
