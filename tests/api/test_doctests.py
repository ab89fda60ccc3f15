"""The examples in the docstrings of the main API entry points run, from the repository root
(they read ``examples/``)."""

from __future__ import annotations

import doctest
import importlib
import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MODULES = ["inwheel.solvers", "inwheel.design", "inwheel.optimize", "inwheel.castigliano",
           "inwheel.requirements", "inwheel.sensitivity"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    module = importlib.import_module(name)
    res = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 0, f"{name} has no docstring examples"
    assert res.failed == 0
    assert os.getcwd() == str(ROOT)
