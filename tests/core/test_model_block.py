"""The ``model`` block: what a solve modelled, in the JSON and in what ``analyze`` prints."""

from __future__ import annotations

import json
from pathlib import Path

from inwheel.cli import main
from inwheel.design import AS_BUILT_READING, THESIS_READING, load_design
from inwheel.response import model_block
from inwheel.solvers import analyze

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
KEYS = {"wheel", "width", "clamp", "wedge_gap", "curved_stress", "summary"}


def test_the_block_states_clamp_width_and_stress_reading():
    built = load_design(EXAMPLES / "handtruck_fixed.toml").with_changes(
        **{"mesh.elements": 40, "load.angles": 1})
    d = built.with_changes(**THESIS_READING)
    m = analyze(d, curve=False, torsion=False).model
    assert set(m) == KEYS
    assert m["clamp"] == "embedded" and m["width"] == "plane stress" and m["wedge_gap"] is None
    assert m["curved_stress"] is False
    # the defaults: the one-piece wheel at its real width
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
    assert model_block(fixed, "calculix")["clamp"] == fixed.joints.clamp == "fused"
    thesis = fixed.with_changes(**{"joints.clamp": "embedded"})
    assert model_block(thesis, "calculix")["clamp"] == "embedded"


def test_analyze_prints_and_writes_the_model(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["analyze", str(EXAMPLES / "handtruck_fixed.toml"), "--no-curve",
                 "--angles", "1", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    rec = json.loads(out.read_text())
    assert set(rec["model"]) == KEYS
    assert f"model: {rec['model']['summary']}" in printed


def test_as_built_flag_reads_the_one_piece_wheel_at_its_width(tmp_path):
    """``--as-built`` (the defaults): fused clamp, plate width, curved-bar stress; ``--thesis``
    the embedded clamp, plane stress, straight-beam stress; an explicit ``--width`` given with
    either wins. On the thesis's fixed wheel the as-built K lies near CalculiX's one-piece 3D
    wheel (30.228 N/mm, docs/calculix.md) and well above the thesis's embedded clamp."""
    f = str(EXAMPLES / "handtruck_fixed.toml")
    runs = {"default": [], "built": ["--as-built"], "built_plane": ["--as-built", "--width",
                                                                  "plane"],
            "thesis": ["--thesis"], "thesis_plate": ["--thesis", "--width", "plate"]}
    rec = {}
    for name, flags in runs.items():
        out = tmp_path / f"{name}.json"
        assert main(["analyze", f, "--no-curve", "--angles", "1", *flags,
                     "--json", str(out)]) == 0
        rec[name] = json.loads(out.read_text())
    rb, rt = rec["built"], rec["thesis"]
    assert rb["model"] == rec["default"]["model"]
    assert rb["model"]["clamp"] == "fused" and rb["model"]["curved_stress"] is True
    assert rb["model"]["width"].startswith("real width")
    assert rec["built_plane"]["model"]["width"] == "plane stress"
    assert rec["built_plane"]["model"]["clamp"] == "fused"
    assert rt["model"]["clamp"] == "embedded" and rt["model"]["curved_stress"] is False
    assert rt["model"]["width"] == "plane stress"
    assert rec["thesis_plate"]["model"]["width"].startswith("real width")
    k = {n: r["stiffness_N_per_mm"][0] for n, r in rec.items()}
    assert k["default"] == k["built"]
    assert abs(k["built"] / 30.228 - 1) < 0.03 and k["built"] > 1.25 * k["thesis"]
    assert k["built_plane"] < k["built"] and k["thesis_plate"] > k["thesis"]


def test_as_built_and_thesis_exclude_each_other(capsys):
    import pytest

    with pytest.raises(SystemExit):
        main(["analyze", str(EXAMPLES / "handtruck_fixed.toml"), "--as-built", "--thesis"])
    assert "not allowed with argument" in capsys.readouterr().err


def test_the_defaults_are_the_as_built_reading() -> None:
    # a file that sets none of the reading's fields gets AS_BUILT_READING; the two readings
    # change the same fields, so one undoes the other
    d = load_design(EXAMPLES / "handtruck_fixed.toml")
    got = {"joints.clamp": d.joints.clamp, "mesh.width": d.mesh.width,
           "mesh.curved_stress": d.mesh.curved_stress}
    assert got == dict(AS_BUILT_READING)
    assert set(THESIS_READING) == set(AS_BUILT_READING)
    assert d.with_changes(**THESIS_READING).with_changes(**AS_BUILT_READING) == d
