"""``inwheel optimize`` and ``inwheel runs show`` end to end (small problems)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from opt_helpers import small_raw, write_design

from inwheel.cli import main


@pytest.fixture()
def design(tmp_path: Path) -> Path:
    return write_design(tmp_path / "d.toml", small_raw(budget=12))


def test_optimize_json_plot_design_out(tmp_path: Path, design: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run.db"
    rc = main(["optimize", str(design), "--out", str(out), "--json", str(tmp_path / "o.json"),
               "--plot", str(tmp_path / "o.png"), "--design-out", str(tmp_path / "best.toml")])
    assert rc == 0
    text = capsys.readouterr()
    assert "12 evaluations" in text.out and "mean stiffness" in text.out
    assert "12/12" in text.err                           # the progress line
    rec = json.loads((tmp_path / "o.json").read_text())
    assert main(["analyze", str(tmp_path / "best.toml"), "--json",
                 str(tmp_path / "a.json")]) == 0     # the best design is accepted unchanged
    ref = json.loads((tmp_path / "a.json").read_text())
    assert set(ref) <= set(rec)
    assert rec["evaluations"] == 12 and rec["wall_s"] > 0 and rec["run"] == str(out)
    assert rec["stiffness_N_per_mm"] == ref["stiffness_N_per_mm"]
    assert (tmp_path / "o.png").stat().st_size > 1000

    capsys.readouterr()
    assert main(["runs", "show", str(out), "--plot", str(tmp_path / "h.png"),
                 "--design-out", str(tmp_path / "b2.toml")]) == 0
    shown = capsys.readouterr().out
    assert "session 1" in shown and "cmaes (seed 1)" in shown
    assert (tmp_path / "b2.toml").read_text() == (tmp_path / "best.toml").read_text()
    assert (tmp_path / "h.png").stat().st_size > 1000


def test_resume_cli_extends_budget(tmp_path: Path, design: Path) -> None:
    out = tmp_path / "run.db"
    assert main(["optimize", str(design), "--out", str(out), "--budget", "4", "--quiet"]) == 0
    assert (tmp_path / "run.png").stat().st_size > 1000       # the picture by default
    assert main(["optimize", "--resume", str(out), "--budget", "8", "--quiet", "--no-plot",
                 "--json", str(tmp_path / "o.json")]) == 0
    assert json.loads((tmp_path / "o.json").read_text())["evaluations"] == 8


@pytest.mark.parametrize("argv_tail, words", [
    (["--budget", "0"], "--budget: the evaluation budget must be at least 1"),
    (["--workers", "0"], "--workers: must be at least 1"),
    (["--plot", "x.gif"], "--plot"),
])
def test_bad_arguments(tmp_path: Path, design: Path, argv_tail: list[str], words: str,
                       capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["optimize", str(design), "--out", str(tmp_path / "r.db"), *argv_tail])
    err = capsys.readouterr().err
    assert rc == 2 and words in err and err.count("\n") == 1
    assert not (tmp_path / "r.db").exists()


def test_unknown_variable_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    d = write_design(tmp_path / "d.toml", small_raw(variables={"H_MIDD": [1.0, 2.0]}))
    assert main(["optimize", str(d), "--out", str(tmp_path / "r.db")]) == 2
    err = capsys.readouterr().err
    assert "optimize.variables.H_MIDD" in err and "H_MID" in err
    assert not (tmp_path / "r.db").exists()


def test_existing_out_and_bad_resume(tmp_path: Path, design: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r.db"
    out.write_bytes(b"not a run")
    assert main(["optimize", str(design), "--out", str(out)]) == 2
    assert "exists" in capsys.readouterr().err
    assert main(["optimize", "--resume", str(out)]) == 2
    assert "not an inwheel run store" in capsys.readouterr().err
    assert main(["runs", "show", str(out)]) == 2
    assert out.read_bytes() == b"not a run"
    assert main(["optimize", str(design), "--resume", str(out)]) == 2


def test_spring_count_study(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    d = write_design(tmp_path / "d.toml", small_raw(budget=6))
    assert main(["optimize", str(d), "--n-spokes", "6,7", "--out", str(tmp_path / "s.db"),
                 "--quiet", "--no-plot", "--json", str(tmp_path / "s.json")]) == 0
    out = capsys.readouterr().out
    assert "spring-count study" in out and "best: N_SPK = " in out
    assert (tmp_path / "s.n6.db").exists() and (tmp_path / "s.n7.db").exists()
    rec = json.loads((tmp_path / "s.json").read_text())
    assert rec["run"] in (str(tmp_path / "s.n6.db"), str(tmp_path / "s.n7.db"))


def test_gradient_cli_keeps_the_json_keys_and_resumes(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    # `--algorithm gradient --json F` writes today's keys: wall_s, optimization.targets_met
    d = write_design(tmp_path / "g.toml", small_raw(budget=30))
    out, js = tmp_path / "run.db", tmp_path / "g.json"
    assert main(["optimize", str(d), "--algorithm", "gradient", "--out", str(out),
                 "--json", str(js), "--no-plot", "--quiet"]) == 0
    rec = json.loads(js.read_text())
    opt = rec["optimization"]
    assert opt["algorithm"] == "gradient" and opt["targets_met"] is True
    assert 0 < rec["wall_s"] < 60 and rec["evaluations"] <= 30
    # the top-level K and S are the final analysis at the design's own mesh (240 elements);
    # targets_met is the search's verdict on its 12-element mesh (one load angle)
    assert opt["search_elements"] == 12
    assert len(rec["stiffness_N_per_mm"]) == 1 and rec["max_stress_MPa"] > 0
    # the store shows the run; a resume with a larger budget replays it and carries on
    capsys.readouterr()
    assert main(["runs", "show", str(out)]) == 0
    assert "gradient (seed 1)" in capsys.readouterr().out
    assert main(["optimize", "--resume", str(out), "--budget", "40", "--quiet", "--no-plot",
                 "--json", str(js)]) == 0
    again = json.loads(js.read_text())
    assert again["optimization"]["targets_met"] is True
    assert again["stiffness_N_per_mm"] == pytest.approx(rec["stiffness_N_per_mm"], rel=1e-2)
