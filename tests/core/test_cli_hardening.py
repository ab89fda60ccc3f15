"""No traceback, no NaN reported as success, no physically impossible result without a word:
each item of the hardening issue as a test, through ``inwheel.cli.main`` in-process."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomli_w

from inwheel.cli import main
from inwheel.errors import ConvergenceError, GeometryError, InputError

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
FIXED = EXAMPLES / "handtruck_fixed.toml"
MECH = EXAMPLES / "wheelchair_rps.toml"
SPRING = EXAMPLES / "spring_cantilever.toml"
FAST = ["--elements", "40", "--angles", "1", "--no-curve"]


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``inwheel ARGV``; argparse's exit counts as a code."""
    try:
        rc = main([str(a) for a in argv])
    except SystemExit as exc:
        rc = int(exc.code or 0)
    out, err = capsys.readouterr()
    return rc, out, err


def one_line(err: str) -> str:
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


def variant(tmp_path: Path, base: Path = FIXED, name: str = "v.toml",
            **changes: Any) -> Path:
    """A copy of ``base`` with dotted keys changed (``"material.E": 10``; None deletes)."""
    data = tomllib.loads(base.read_text())
    for key, value in changes.items():
        node = data
        *parts, last = key.split(".")
        for p in parts:
            node = node.setdefault(p, {})
        if value is None:
            node.pop(last, None)
        else:
            node[last] = value
    out = tmp_path / name
    out.write_text(tomli_w.dumps(data))
    return out


def material(E: float) -> dict[str, Any]:
    return {"material": {"E": E, "nu": 0.35}}


# ------------------------------------------------------------------------------------------
# 1. non-finite results are failures, never success; JSON never holds NaN
def test_load_nan_override_is_a_flag_error(capsys: pytest.CaptureFixture[str]) -> None:
    rc, _, err = run(["analyze", FIXED, "--load", "nan"], capsys)
    assert rc == 2 and one_line(err).startswith("inwheel: error: --load: must be a finite")


@pytest.mark.parametrize("key, value, field", [
    ("load.max_load", 1e300, "load.max_load"), ("material.E", 1e300, "material.E"),
    ("wheel.width", 1e300, "wheel.width"), ("load.max_load", 1e10, "load.max_load"),
])
def test_huge_values_are_field_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                      key: str, value: float, field: str) -> None:
    changes: dict[str, Any] = {key: value}
    if key == "material.E":
        changes = {"material": {"E": value, "nu": 0.35}}
    rc, _, err = run(["analyze", variant(tmp_path, **changes), *FAST], capsys)
    assert rc == 2 and one_line(err).startswith(f"inwheel: error: {field}: must be <=")


def test_a_tiny_modulus_is_a_field_error(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    """E = 1e-300 used to give a NaN result; it is refused as input (E > 1e-3 MPa) before any
    solve, and nothing is written."""
    js = tmp_path / "r.json"
    rc, out, err = run(["analyze", variant(tmp_path, **material(1e-300)), *FAST,
                        "--json", js], capsys)
    assert rc == 2 and "material.E: must be >" in one_line(err)
    assert not js.exists() and "nan" not in out


def test_make_response_refuses_non_finite_numbers(fixed_design: Any) -> None:
    from inwheel.response import check_finite

    check_finite("test", a=np.ones(3), b=2.0, c=None)
    with pytest.raises(ConvergenceError, match=r"the result is not finite: b, c \(test\)"):
        check_finite("test", a=np.ones(3), b=np.array([1.0, np.nan]), c=np.inf)


def test_spring_thin_section_is_a_field_error(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, err = run(["spring", variant(tmp_path, SPRING, **{"spring.thickness": 1e-200})],
                       capsys)
    assert rc == 2 and "spring.thickness: a section size must be at least 0.001 mm" in one_line(err)
    assert "rigid" not in out


def test_spring_non_finite_summary_is_a_failure() -> None:
    from inwheel.commands.spring import check_finite_summary

    check_finite_summary({"k": [1.0, 2.0], "s": {"x": 1.0}}, "ok")
    with pytest.raises(ConvergenceError, match=r"not finite: compliance, energy\.bending"):
        check_finite_summary({"compliance": [[1.0, float("nan")]],
                              "energy": {"bending": float("inf")}}, "s")


def test_spring_overflow_is_one_line(tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    """E = 1e-300 MPa on a 1 µm section made 1/(E·I) overflow; the spring file now refuses
    such a modulus as input (E > 1e-3 MPa), one line, no JSON written."""
    f = variant(tmp_path, SPRING, material={"E": 1e-300, "nu": 0.35},
                **{"spring.thickness": 0.001})
    rc, out, err = run(["spring", f, "--json", tmp_path / "s.json"], capsys)
    assert rc == 2 and "must be >" in one_line(err)
    assert not (tmp_path / "s.json").exists() and out == ""


# ------------------------------------------------------------------------------------------
# 2. the hub travelling through the rim
# E = 10 MPa: the thesis's reading travels 77.7 mm at 200 N; the as-built wheel (the default)
# is a third stiffer and reaches the rim only at about 214 N, so that case reads the thesis's way
@pytest.mark.parametrize("E, travel, flags", [(10.0, 77.5, ["--thesis"]), (0.01, 4.15e3, [])])
def test_travel_beyond_the_gap_is_an_error(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                           E: float, travel: float, flags: list[str]) -> None:
    js = tmp_path / "r.json"
    rc, _, err = run(["analyze", variant(tmp_path, **material(E)), "--elements", "40",
                      "--angles", "1", *flags, "--json", js], capsys)
    line = one_line(err)
    assert rc == 2 and "load.value: the hub travels" in line
    assert "free gap 66.5 mm" in line and "it reaches the rim at about" in line
    assert not js.exists()


def test_contact_load_interpolates_the_curve() -> None:
    from inwheel.response import contact_load

    t = np.array([0.0, 10.0, 30.0, 70.0])
    f = np.array([0.0, 100.0, 200.0, 250.0])
    # the gap 50 mm lies between (30, 200) and (70, 250): 200 + (50-30)/(70-30)·50
    assert contact_load(t, f, 50.0) == pytest.approx(200.0 + (50.0 - 30.0) / 40.0 * 50.0,
                                                     rel=1e-12)
    assert contact_load(t, f, 80.0) is None


def test_check_travel_errors_and_warnings(fixed_design: Any) -> None:
    from inwheel.response import check_travel, free_gap

    gap = free_gap(fixed_design)
    assert gap == pytest.approx(90.0 - 23.5)
    curve_t, curve_f = np.array([0.0, 30.0, 80.0]), np.array([0.0, 200.0, 400.0])
    w = check_travel(fixed_design, [30.0], [0.0], curve_t, curve_f)
    assert len(w) == 1 and f"{200 + (gap - 30) / 50 * 200:.4g} N" in w[0]
    assert check_travel(fixed_design, [30.0], [0.0], curve_t[:2], curve_f[:2]) == []
    with pytest.raises(GeometryError) as ei:  # |(along, across)| counts
        check_travel(fixed_design, [60.0], [30.0], curve_t, curve_f)
    assert ei.value.field == "load.value"


def test_curve_beyond_the_gap_is_a_warning_in_table_and_json(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = variant(tmp_path, **material(100.0), **{"load.max_load": 3000.0})
    js = tmp_path / "r.json"
    rc, out, err = run(["analyze", f, "--elements", "40", "--angles", "1", "--json", js],
                       capsys)
    assert rc == 0 and err == ""
    assert "WARNING: the hub reaches the rim" in out
    data = json.loads(js.read_text())
    assert len(data["warnings"]) == 1 and "reaches the rim" in data["warnings"][0]


def test_the_bundled_design_has_no_warning(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    js = tmp_path / "r.json"
    assert run(["analyze", FIXED, "--elements", "40", "--json", js], capsys)[0] == 0
    assert json.loads(js.read_text())["warnings"] == []


# ------------------------------------------------------------------------------------------
# 4. file errors are one line naming the path
@pytest.mark.parametrize("argv", [
    ["check"], ["analyze"], ["spring"], ["mechanism", "static"], ["mechanism", "simulate"],
    ["import"], ["export", "--format", "svg"], ["verify"], ["materials", "--rank"],
])
def test_a_folder_or_a_binary_file_is_one_line(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str],
                                               argv: list[str]) -> None:
    binary = tmp_path / "b.toml"
    binary.write_bytes(bytes(range(256)))
    extra = ["--out", tmp_path / "x.toml"] if argv == ["import"] else []
    for path, words in ((tmp_path, "is a folder"), (binary, "")):
        rc, _, err = run([*argv, path, *extra], capsys)
        line = one_line(err)
        assert rc == 2 and str(path) in line and words in line


def test_an_unreadable_design_file_is_one_line(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str],
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    f = variant(tmp_path)

    def deny(self: Path, *a: object, **k: object) -> str:
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "read_text", deny)
    rc, _, err = run(["check", f], capsys)
    assert rc == 2 and "permission denied" in one_line(err) and str(f) in err


def test_an_unexpected_os_error_is_one_line(capsys: pytest.CaptureFixture[str],
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    import inwheel.commands.wheel as wheel

    def boom(args: Any) -> int:
        raise OSError(5, "Input/output error", "/some/file")

    monkeypatch.setattr(wheel, "cmd_check", boom)
    rc, _, err = run(["check", FIXED], capsys)
    assert rc == 1 and one_line(err) == "inwheel: error: /some/file: Input/output error"


def test_an_internal_error_is_one_line(capsys: pytest.CaptureFixture[str],
                                       monkeypatch: pytest.MonkeyPatch) -> None:
    import inwheel.commands.wheel as wheel

    def boom(args: Any) -> int:
        raise RuntimeError("unexpected\nthing")

    monkeypatch.setattr(wheel, "cmd_check", boom)
    rc, _, err = run(["check", FIXED], capsys)
    assert rc == 1 and "internal error: RuntimeError: unexpected thing" in one_line(err)


# ------------------------------------------------------------------------------------------
# 5. outputs are checked before any work
def test_outputs_are_checked_before_the_work(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "d").mkdir()
    d = tmp_path / "d"
    cases = [
        (["analyze", FIXED, "--json", d], "--json", "is a folder"),
        (["analyze", FIXED, "--json", ""], "--json", "an empty file name"),
        (["analyze", FIXED, "--json", tmp_path / "no" / "r.json"], "--json", "does not exist"),
        (["analyze", FIXED, "--plot", tmp_path / "p.bmp"], "--plot", "must end in"),
        (["optimize", EXAMPLES / "optimize_handtruck_fixed.toml", "--design-out", d],
         "--design-out", "is a folder"),
        (["optimize", EXAMPLES / "optimize_handtruck_fixed.toml", "--out",
          tmp_path / "no" / "r.db"], "--out", "does not exist"),
        (["runs", "show", tmp_path / "missing.db", "--json", d], "--json", "is a folder"),
        (["import", FIXED, "--out", d, "--force"], "--out", "is a folder"),
        (["spring", SPRING, "--plot", tmp_path / "x.bmp"], "--plot", "must end in"),
        (["spring", SPRING, "--json", d], "--json", "is a folder"),
        (["mechanism", "static", MECH, "--json", d], "--json", "is a folder"),
        (["mechanism", "simulate", MECH, "--plot", d], "--plot", "is a folder"),
        (["verify", FIXED, "--solvers", "beam", "--json", d], "--json", "is a folder"),
    ]
    for argv, flag, words in cases:
        rc, out, err = run(argv, capsys)
        line = one_line(err)
        assert rc == 2 and line.startswith(f"inwheel: error: {flag}: ") and words in line, line
        assert out == ""  # nothing computed, nothing printed
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d"]


def test_read_only_folder_for_the_run_store(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    import os

    ro = tmp_path / "ro"
    ro.mkdir()
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, m: False if Path(p) == ro else real(p, m))
    rc, out, err = run(["optimize", EXAMPLES / "optimize_handtruck_fixed.toml", "--out",
                        ro / "r.db", "--quiet"], capsys)
    assert rc == 2 and "--out: folder" in one_line(err) and "is not writable" in err
    assert list(ro.iterdir()) == []


def test_writing_to_dev_full_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full here")
    rc, _, err = run(["mechanism", "static", MECH, "--json", "/dev/full"], capsys)
    assert rc == 2 and one_line(err).startswith("inwheel: error: --json: cannot write "
                                                "/dev/full")


# ------------------------------------------------------------------------------------------
# 6. writes are atomic (the kill and size-limit tests are in test_fileio.py)
def test_save_design_is_atomic(tmp_path: Path, fixed_design: Any,
                               monkeypatch: pytest.MonkeyPatch) -> None:
    import inwheel.design as design_mod

    target = tmp_path / "d.toml"
    target.write_text("old = 1\n")

    def broken(d: Any) -> str:
        raise OSError(28, "No space left on device", str(target))

    design_mod.save_design(fixed_design, target)
    assert design_mod.load_design(target) == design_mod.load_design(target)
    good = target.read_text()
    monkeypatch.setattr(design_mod, "dumps_design", broken)
    with pytest.raises(OSError):
        design_mod.save_design(fixed_design, target)
    assert target.read_text() == good
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.toml"]


# ------------------------------------------------------------------------------------------
# 11. check runs every validation of analyze and optimize
def test_check_rejects_what_analyze_rejects(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    disp = variant(tmp_path, **{"load.type": "displacement", "load.value": 10.0})
    for cmd in (["check", disp], ["analyze", disp, *FAST]):
        rc, _, err = run(cmd, capsys)
        assert rc == 2 and "load.max_load: the maximum displacement must be smaller than the " \
            "free gap 66.5 mm" in one_line(err)
    small = variant(tmp_path, name="m.toml", **{"load.max_load": 100.0})
    rc, _, err = run(["check", small], capsys)
    assert rc == 2 and "load.max_load: the maximum load must be at least" in one_line(err)


def test_check_rejects_what_optimize_rejects(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    opt = EXAMPLES / "optimize_handtruck_fixed.toml"
    assert run(["check", opt], capsys)[0] == 0
    bad = variant(tmp_path, opt, **{"optimize.variables.M_V": [35.0, 400.0]})
    rc, _, err = run(["check", bad], capsys)
    assert rc == 2 and "optimize.variables.M_V: upper bound 400" in one_line(err)


# ------------------------------------------------------------------------------------------
# 12. mechanism commands
@pytest.mark.parametrize("flags, words", [
    (["--dt-out", "0"], "--dt-out: must be > 0 s"),
    (["--dt-out", "-1"], "--dt-out: must be > 0 s"),
    (["--dt-out", "1e-9"], "--dt-out: t_end / dt_out + 1 = 2e+09 output points exceed the "
                           "limit of 100000"),
    (["--t-end", "1e9"], "--t-end: must be <= 1000000 s"),
    (["--t-end", "1e5"], "--dt-out: t_end / dt_out + 1 = 2e+07 output points"),
    (["--t-end", "nan"], "--t-end: must be a finite number"),
    (["--load", "inf"], "--load: must be a finite number"),
    (["--t-on", "-1"], "--t-on: must be >= 0 s"),
])
def test_simulate_flag_ranges(capsys: pytest.CaptureFixture[str], flags: list[str],
                              words: str) -> None:
    rc, out, err = run(["mechanism", "simulate", MECH, *flags], capsys)
    assert rc == 2 and words in one_line(err) and out == ""


def test_static_load_nan(capsys: pytest.CaptureFixture[str]) -> None:
    rc, _, err = run(["mechanism", "static", MECH, "--load", "nan"], capsys)
    assert rc == 2 and "--load: must be a finite number" in one_line(err)


@pytest.mark.parametrize("text, words", [
    ("", "has no [mechanism] table"),
    ("[simulation]\nt_end_s = 1\n", "has no [mechanism] table"),
    ("[mechanism]\nchains = 1000\n", "mechanism.chains: must be at most 12"),
    ("[mechanism]\n[simulation]\nt_end_s = -1\n", "simulation.t_end_s: must be > 0 s"),
    ("[mechanism]\n[simulation]\nt_ned_s = 1\n", "simulation.t_ned_s: unknown key"),
])
@pytest.mark.parametrize("cmd", ["simulate", "static", "sweep"])
def test_mechanism_file_checks(tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str,
                               words: str, cmd: str) -> None:
    f = tmp_path / "m.toml"
    f.write_text(text)
    rc, _, err = run(["mechanism", cmd, f], capsys)
    assert rc == 2 and words in one_line(err)


def test_simulate_takes_t_end_from_the_file(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    text = MECH.read_text().replace("t_end_s = 2.0", "t_end_s = 0.02")
    f = tmp_path / "m.toml"
    f.write_text(text)
    js = tmp_path / "s.json"
    assert run(["mechanism", "simulate", f, "--json", js], capsys)[0] == 0
    assert json.loads(js.read_text())["t_s"][-1] == pytest.approx(0.02, rel=1e-12)


def test_simulation_library_limits() -> None:
    from inwheel.dynamics.integrate import MAX_OUTPUT_POINTS, simulate
    from inwheel.dynamics.mechanism import MAX_CHAINS, Mechanism, MechanismLoad

    mech = Mechanism()
    with pytest.raises(InputError, match="dt_out: must be a finite number > 0 s"):
        simulate(mech, 1.0, dt_out=0.0)
    with pytest.raises(InputError, match=f"limit of {MAX_OUTPUT_POINTS}"):
        simulate(mech, 1.0, dt_out=1.0 / MAX_OUTPUT_POINTS / 2)
    with pytest.raises(InputError, match="mechanism.chains"):
        Mechanism(chains=MAX_CHAINS + 1)
    with pytest.raises(InputError, match="load.t_on"):
        MechanismLoad.downward(10.0, kind="step", t_on=float("nan"))


# ------------------------------------------------------------------------------------------
# 13. size limits
@pytest.mark.parametrize("argv, words", [
    (["--angles", "100000"], "--angles: must be at most 1000"),
    (["--angles", "0"], "--angles: must be at least 1"),
    (["--elements", "5000000"], "--elements: must be at most 100000"),
    (["--elements", "1"], "--elements: must be at least 2"),
])
def test_analyze_size_flags(capsys: pytest.CaptureFixture[str], argv: list[str],
                            words: str) -> None:
    rc, out, err = run(["analyze", FIXED, *argv], capsys)
    assert rc == 2 and words in one_line(err) and out == ""


def test_file_angles_limit(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc, _, err = run(["check", variant(tmp_path, **{"load.angles": 1_000_000})], capsys)
    assert rc == 2 and "load.angles: must be at most 1000" in one_line(err)


# ------------------------------------------------------------------------------------------
# 14. minor
def test_scheduler_garbage(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("distributed")
    rc, _, err = run(["optimize", EXAMPLES / "optimize_handtruck_fixed.toml", "--scheduler",
                      "garbage", "--out", tmp_path / "r.db", "--quiet"], capsys)
    assert rc == 2 and one_line(err).startswith("inwheel: error: --scheduler: ")
    assert not (tmp_path / "r.db").exists()


@pytest.mark.parametrize("changes, words", [
    ({"wheel.n_spokes": 1e30}, "wheel.n_spokes: must be at most 1000"),
    ({"spoke.via": [[60.0, 40.0, 99.0]]}, "spoke.via[0]: must be a list of 2 values"),
    ({"material": {"E": 3100.0, "nu": 0.35, "yield_strength": -50.0}},
     "material.yield_strength: must be > 0 MPa"),
    ({"load.type": "displacement", "load.value": 10.0, "load.max_load": 400.0},
     "load.max_load: the maximum displacement must be smaller than the free gap"),
    ({"load.type": "displacement", "load.value": 70.0, "load.max_load": None},
     "load.value: a prescribed displacement must be smaller than the free gap 66.5 mm"),
])
def test_minor_field_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                            changes: dict[str, Any], words: str) -> None:
    rc, _, err = run(["check", variant(tmp_path, **changes)], capsys)
    assert rc == 2 and words in one_line(err)


def test_readme_shows_what_analyze_prints(capsys: pytest.CaptureFixture[str]) -> None:
    readme = (ROOT / "README.md").read_text()
    start = readme.index("$ inwheel analyze examples/handtruck_fixed.toml\n")
    block = readme[start:readme.index("```", start)].splitlines()[1:]
    rc, out, _ = run(["analyze", FIXED], capsys)
    assert rc == 0
    printed = out.splitlines()
    shown = [line for line in block if "…" not in line]
    assert len(shown) >= 10 and all(line in printed for line in shown), \
        [line for line in shown if line not in printed]
