"""The numbered example scripts are tested documentation: each runs and checks one number."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def load(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def test_thesis_fixed_comparison() -> None:
    rows = load("01_thesis_fixed_comparison").rows()
    k = {(label.split(",")[0] + ("-macro" if "macro" in label else ""), hub): kk
         for label, hub, kk, _, _ in rows}
    # the joint model ordering explained in docs/analysis.md ...
    assert k[("keypoint", "locked")] < k[("embedded", "locked")] < k[("embedded-macro",
                                                                     "locked")]
    # ... and the thesis macro's band reading within 5 % of the thesis's 27 N/mm
    assert abs(k[("embedded-macro", "locked")] / 27.0 - 1.0) < 0.05
    # the default reading (as built) within 3 % of CalculiX's one-piece 3D wheel (30.228 N/mm,
    # docs/calculix.md), the band issue 13 §1 asks of it
    assert abs(k[("fused", "locked")] / 30.228 - 1.0) < 0.03
