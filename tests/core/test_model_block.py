"""The ``model`` block: what a solve modelled, in the JSON and in what ``analyze`` prints."""

from __future__ import annotations

import json
from pathlib import Path

from inwheel.cli import main
from inwheel.design import load_design
from inwheel.response import model_block
from inwheel.solvers import analyze

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
KEYS = {"wheel", "width", "clamp", "wedge_gap", "curved_stress", "summary"}


def test_the_block_states_clamp_width_and_stress_reading():
    d = load_design(EXAMPLES / "handtruck_fixed.toml").with_changes(
        **{"mesh.elements": 40, "load.angles": 1})
    m = analyze(d, curve=False, torsion=False).model
    assert set(m) == KEYS
    assert m["clamp"] == "embedded" and m["width"] == "plane stress" and m["wedge_gap"] is None
    built = d.with_changes(**{"joints.clamp": "fused", "mesh.width": "plate",
                              "mesh.curved_stress": True})
    m2 = analyze(built, curve=False, torsion=False).model
    assert m2["clamp"] == "fused" and m2["wedge_gap"] == built.joints.wedge_gap
    assert "one piece" in str(m2["summary"]) and "real width" in str(m2["summary"])
    assert m2["curved_stress"] is True


def test_pinned_springs_have_no_clamp_and_calculix_models_name_themselves():
    rev = load_design(EXAMPLES / "handtruck_revolute.toml")
    assert model_block(rev, "beam")["clamp"] is None
    fixed = load_design(EXAMPLES / "handtruck_fixed.toml")
    one = model_block(fixed, "calculix-onepiece-3d")
    assert one["clamp"] is None and one["width"] == "3D bricks, real width"
    assert model_block(fixed, "calculix")["clamp"] == "embedded"


def test_analyze_prints_and_writes_the_model(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["analyze", str(EXAMPLES / "handtruck_fixed.toml"), "--no-curve",
                 "--angles", "1", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    rec = json.loads(out.read_text())
    assert set(rec["model"]) == KEYS
    assert f"model: {rec['model']['summary']}" in printed
