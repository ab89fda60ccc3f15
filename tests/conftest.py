"""Shared fixtures: the bundled example designs."""

from __future__ import annotations

from pathlib import Path

import pytest

from inwheel.design import Design, load_design

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


@pytest.fixture(scope="session")
def fixed_design() -> Design:
    return load_design(EXAMPLES / "handtruck_fixed.toml")


@pytest.fixture(scope="session")
def revolute_design() -> Design:
    return load_design(EXAMPLES / "handtruck_revolute.toml")
