"""The outcome counts of the property tests: every generated input is counted by file format
and outcome (result, InputError, GeometryError, ConvergenceError); the counts are printed in
the terminal summary and written to ``property-outcomes.json`` under the session's base
temporary directory."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from prop_support import CATEGORIES, OUTCOMES

_JSON: dict[str, Any] = {}


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory, request: pytest.FixtureRequest) -> Path:
    """A folder for one test module's generated files (rewritten by every example)."""
    return tmp_path_factory.mktemp(request.module.__name__.rpartition(".")[2])


@pytest.fixture(scope="session", autouse=True)
def _outcome_file(tmp_path_factory: pytest.TempPathFactory) -> Any:
    yield
    if OUTCOMES:
        path = tmp_path_factory.getbasetemp() / "property-outcomes.json"
        path.write_text(json.dumps(_table(), indent=1) + "\n", "utf-8")
        _JSON["path"] = str(path)


def _table() -> dict[str, dict[str, int]]:
    out: dict[str, dict[str, int]] = {}
    for (fmt, cat), n in sorted(OUTCOMES.items()):
        out.setdefault(fmt, dict.fromkeys(CATEGORIES, 0))[cat] = n
    return out


def pytest_terminal_summary(terminalreporter: Any) -> None:
    if not OUTCOMES:
        return
    tr = terminalreporter
    tr.section("property tests: generated inputs by outcome")
    tr.write_line(f"{'format':<28}" + "".join(f"{c:>18}" for c in CATEGORIES) + f"{'total':>9}")
    for fmt, row in _table().items():
        tr.write_line(f"{fmt:<28}" + "".join(f"{row[c]:>18}" for c in CATEGORIES)
                      + f"{sum(row.values()):>9}")
    if "path" in _JSON:
        tr.write_line(f"written to {_JSON['path']}")
