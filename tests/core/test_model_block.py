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


def test_as_built_flag_reads_the_one_piece_wheel_at_its_width(tmp_path):
    """``--as-built``: fused clamp, plate width, curved-bar stress; an explicit ``--width``
    given with it wins. On the thesis's fixed wheel the as-built K lies near CalculiX's
    one-piece 3D wheel (30.228 N/mm, docs/calculix.md) and well above the embedded clamp."""
    f = str(EXAMPLES / "handtruck_fixed.toml")
    a, b, c = (tmp_path / n for n in ("a.json", "b.json", "c.json"))
    assert main(["analyze", f, "--no-curve", "--angles", "1", "--json", str(a)]) == 0
    assert main(["analyze", f, "--no-curve", "--angles", "1", "--as-built",
                 "--json", str(b)]) == 0
    assert main(["analyze", f, "--no-curve", "--angles", "1", "--as-built", "--width",
                 "plane", "--json", str(c)]) == 0
    ra, rb, rc = (json.loads(p.read_text()) for p in (a, b, c))
    assert rb["model"]["clamp"] == "fused" and rb["model"]["curved_stress"] is True
    assert rb["model"]["width"].startswith("real width")
    assert rc["model"]["width"] == "plane stress" and rc["model"]["clamp"] == "fused"
    ka, kb, kc = (r["stiffness_N_per_mm"][0] for r in (ra, rb, rc))
    assert abs(kb / 30.228 - 1) < 0.03 and kb > 1.25 * ka and kc < kb
