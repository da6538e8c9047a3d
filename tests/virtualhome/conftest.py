"""The compiled VirtualHome domains, shared by the VirtualHome tests."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def vh():
    from graphthink.domain import load_domain

    return load_domain(ROOT / "domains" / "virtualhome.gt")


@pytest.fixture(scope="module")
def alf_vh():
    from graphthink.domain import load_domain

    return load_domain(ROOT / "domains" / "alfred_virtualhome.gt")
