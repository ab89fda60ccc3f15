"""Fixtures for the export, materials and report tests: simple closed-form designs."""

from __future__ import annotations

import pytest
from export_cases import annulus_raw

from inwheel.design import Design, design_from_dict


@pytest.fixture(scope="session")
def annulus_fixed() -> Design:
    return design_from_dict(annulus_raw("fixed"))


@pytest.fixture(scope="session")
def annulus_revolute() -> Design:
    return design_from_dict(annulus_raw("revolute"))
