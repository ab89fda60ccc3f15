"""Shared fixtures of the mechanism-dynamics tests."""

from __future__ import annotations

import pytest

from inwheel.dynamics.mechanism import Mechanism


@pytest.fixture(scope="session")
def mech() -> Mechanism:
    """The thesis wheelchair RPS with the bundled default masses."""
    return Mechanism()
