"""Every subcommand with a bad value for each of its flags (NaN, negative, zero, huge, the
wrong type, a missing file, a folder, an unwritable path): exit 2 and exactly one line on
stderr, no traceback, nothing on stdout (the check comes before any work). In-process
(``inwheel.cli.main``) to stay fast."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from inwheel.cli import main

ROOT = Path(__file__).resolve().parents[2]
EX = ROOT / "examples"
D = str(EX / "handtruck_fixed.toml")
OPT = str(EX / "optimize_handtruck_fixed.toml")
SP = str(EX / "spring_cantilever.toml")
M = str(EX / "wheelchair_rps.toml")
REQ = str(EX / "requirements_handtruck.toml")

# {tmp}: the test's folder (exists); {dir}: a folder there; {missing}: a file that does not
# exist; {nofolder}: a file in a folder that does not exist; {text}: a text file that is not
# TOML of the kind asked for
CASES: list[tuple[str, list[str]]] = [
    # check
    ("check missing", ["check", "{missing}"]),
    ("check folder", ["check", "{dir}"]),
    ("check text", ["check", "{text}"]),
    # analyze
    *[(f"analyze {flag} {v}", ["analyze", D, f"{flag}={v}"]) for flag, values in {
        "--angles": ["x", "-1", "0", "100000", "1.5"],
        "--hub": ["sideways"],
        "--load": ["nan", "inf", "-inf", "1e300", "x", "0"],
        "--clamp": ["glue"],
        "--elements": ["x", "-1", "0", "1", "5000000"],
        "--solver": ["garbage", ""],
        "--json": ["{dir}", "", "{nofolder}"],
        "--plot": ["{tmp}/p.bmp", "{dir}", "{nofolder}.png", ""],
    }.items() for v in values],
    ("analyze missing", ["analyze", "{missing}"]),
    ("analyze folder", ["analyze", "{dir}"]),
    # import
    ("import missing", ["import", "{missing}", "--out", "{tmp}/o.toml"]),
    ("import folder", ["import", "{dir}", "--out", "{tmp}/o.toml"]),
    ("import no --out", ["import", D]),
    ("import --out folder", ["import", D, "--out", "{dir}", "--force"]),
    ("import --out suffix", ["import", D, "--out", "{tmp}/o.txt"]),
    ("import --out nofolder", ["import", D, "--out", "{nofolder}.toml"]),
    # optimize
    ("optimize missing", ["optimize", "{missing}"]),
    ("optimize nothing", ["optimize"]),
    *[(f"optimize {flag} {v}", ["optimize", OPT, "--quiet", "--out", "{tmp}/r.db", f"{flag}={v}"])
      for flag, values in {
        "--algorithm": ["sgd"],
        "--budget": ["0", "-1", "x", "1e30"],
        "--wall": ["0", "-1", "nan", "x"],
        "--seed": ["x", "-1"],
        "--workers": ["0", "-1", "x"],
        "--scheduler": ["garbage"],
        "--n-spokes": ["x", "0", "nan", ""],
        "--pick": ["best"],
        "--json": ["{dir}", "", "{nofolder}"],
        "--plot": ["{tmp}/p.bmp", "{dir}"],
        "--design-out": ["{dir}", "{tmp}/d.txt", "{nofolder}.toml"],
    }.items() for v in values],
    ("optimize --out folder", ["optimize", OPT, "--quiet", "--out", "{dir}"]),
    ("optimize --out nofolder", ["optimize", OPT, "--quiet", "--out", "{nofolder}.db"]),
    ("optimize --resume missing", ["optimize", "--quiet", "--resume", "{missing}"]),
    ("optimize --resume text", ["optimize", "--quiet", "--resume", "{text}"]),
    ("optimize --resume folder", ["optimize", "--quiet", "--resume", "{dir}"]),
    # runs show
    ("runs show missing", ["runs", "show", "{missing}"]),
    ("runs show folder", ["runs", "show", "{dir}"]),
    ("runs show text", ["runs", "show", "{text}"]),
    ("runs show --plot", ["runs", "show", "{missing}", "--plot", "{tmp}/h.bmp"]),
    ("runs show --design-out", ["runs", "show", "{missing}", "--design-out", "{dir}"]),
    ("runs show --json", ["runs", "show", "{missing}", "--json", "{dir}"]),
    # requirements
    ("requirements missing", ["requirements", "{missing}"]),
    ("requirements folder", ["requirements", "{dir}"]),
    ("requirements text", ["requirements", "{text}"]),
    ("requirements no table", ["requirements", D]),
    ("requirements list missing", ["requirements", D, "{missing}"]),
    ("requirements list text", ["requirements", D, "{text}"]),
    *[(f"requirements --json {v}", ["requirements", D, REQ, f"--json={v}"])
      for v in ["{dir}", "", "{nofolder}"]],
    ("report --requirements missing", ["report", D, "--out", "{tmp}/r.html",
                                       "--requirements", "{missing}"]),
    # spring
    ("spring missing", ["spring", "{missing}"]),
    ("spring folder", ["spring", "{dir}"]),
    ("spring text", ["spring", "{text}"]),
    ("spring --optimize", ["spring", SP, "--optimize", "mass"]),
    ("spring --plot", ["spring", SP, "--plot", "{tmp}/x.bmp"]),
    ("spring --plot folder", ["spring", SP, "--plot", "{dir}"]),
    ("spring --json", ["spring", SP, "--json", "{dir}"]),
    ("spring --json nofolder", ["spring", SP, "--json", "{nofolder}"]),
    # materials
    ("materials --rank missing", ["materials", "--rank", "{missing}"]),
    ("materials --rank folder", ["materials", "--rank", "{dir}"]),
    *[(f"materials --temperature {v}", ["materials", "--temperature", v])
      for v in ("nan", "inf", "1e300", "-300", "x")],
    # export
    ("export missing", ["export", "{missing}", "--format", "svg"]),
    ("export no --format", ["export", D]),
    *[(f"export {flag} {v}", ["export", D, "--format", "svg", "--out", "{tmp}/w.svg",
                              f"{flag}={v}"])
      for flag, values in {
        "--format": ["bmp"],
        "--rim-thickness": ["nan", "-1", "0", "x"],
        "--hub-thickness": ["nan", "-1", "0"],
        "--bore": ["nan", "-1", "0", "1e300"],
        "--eye-wall": ["nan", "-1", "0"],
        "--out": ["{dir}", "{tmp}/w.dxf", "{nofolder}.svg"],
    }.items() for v in values],
    # report
    ("report missing", ["report", "{missing}", "--out", "{tmp}/r.html"]),
    ("report no --out", ["report", D]),
    *[(f"report {flag} {v}", ["report", D, "--out", "{tmp}/r.html", f"{flag}={v}"])
      for flag, values in {"--travel": ["nan", "0", "-1", "x"],
                           "--out": ["{dir}", "{tmp}/r.txt", "{nofolder}.html"]}.items()
      for v in values],
    # verify
    ("verify missing", ["verify", "{missing}"]),
    ("verify --solvers", ["verify", D, "--solvers", "garbage"]),
    ("verify --solvers empty", ["verify", D, "--solvers", ","]),
    ("verify --json", ["verify", D, "--solvers", "beam", "--json", "{dir}"]),
    # mechanism
    *[(f"mechanism {cmd} {what}", ["mechanism", cmd, path, *(["{tmp}/a.gif"] if cmd ==
                                                              "animate" else [])])
      for cmd in ("simulate", "animate", "sweep", "static", "stability")
      for what, path in (("missing", "{missing}"), ("folder", "{dir}"), ("text", "{text}"))],
    *[(f"mechanism {cmd} {flag} {v}", ["mechanism", cmd, M,
                                       *(["{tmp}/a.gif"] if cmd == "animate" else []),
                                       f"{flag}={v}"])
      for cmd in ("simulate", "animate")
      for flag, values in {
        "--speed-rpm": ["nan", "1e300", "x"],
        "--load": ["nan", "inf", "1e300"],
        "--load-kind": ["pulse"],
        "--t-on": ["-1", "nan"],
        "--t-ramp": ["-1", "nan"],
        "--t-end": ["0", "-1", "nan", "1e9", "1e5"],
        "--dt-out": ["0", "-1", "nan", "1e-9"],
        "--stabilization": ["magic"],
        "--exaggerate": ["0", "nan", "-1"],
        "--json": ["{dir}", "", "{nofolder}"],
    }.items() for v in values],
    ("mechanism simulate ramp without time", ["mechanism", "simulate", M, "--load-kind", "ramp",
                                              "--load", "10"]),
    ("mechanism simulate --plot", ["mechanism", "simulate", M, "--plot", "{tmp}/p.bmp"]),
    ("mechanism simulate --gif", ["mechanism", "simulate", M, "--gif", "{tmp}/a.png"]),
    ("mechanism animate OUT suffix", ["mechanism", "animate", M, "{tmp}/a.png"]),
    ("mechanism animate OUT folder", ["mechanism", "animate", M, "{dir}"]),
    # gui: refused before a server starts (a design outside the folder, a port out of range)
    ("gui missing", ["gui", "{missing}", "--no-browser"]),
    ("gui --port range", ["gui", "--port", "70000", "--no-browser"]),
    ("gui --port text", ["gui", "--port", "x", "--no-browser"]),
    *[(f"mechanism sweep {flag} {v}", ["mechanism", "sweep", M, f"{flag}={v}"])
      for flag, values in {
        "--param": ["stiffness"],
        "--values": ["x", "nan", ",", "1,inf"],
        "--speed-rpm": ["nan", "1e300"],
        "--load": ["nan", "-inf"],
        "--plot": ["{tmp}/p.bmp", "{dir}"],
        "--json": ["{dir}"],
    }.items() for v in values],
    *[(f"mechanism static {flag} {v}", ["mechanism", "static", M, f"{flag}={v}"])
      for flag, values in {
        "--load": ["nan", "inf", "1e300", "x"],
        "--hub-rotation": ["spinning"],
        "--json": ["{dir}", "{nofolder}"],
    }.items() for v in values],
    *[(f"mechanism stability {flag} {v}", ["mechanism", "stability", M, f"{flag}={v}"])
      for flag, values in {
        "--max-rpm": ["0", "-1", "nan", "1e300"],
        "--step-rpm": ["0", "-1", "nan", "1e-9"],
        "--plot": ["{tmp}/p.bmp", "{dir}"],
        "--json": ["{dir}"],
    }.items() for v in values],
    # ride
    ("ride missing", ["ride", "{missing}", str(EX / "vehicle_handtruck.toml")]),
    ("ride vehicle missing", ["ride", D, "{missing}"]),
    ("ride vehicle folder", ["ride", D, "{dir}"]),
    ("ride vehicle text", ["ride", D, "{text}"]),
    *[(f"ride {flag} {v}", ["ride", D, str(EX / "vehicle_handtruck.toml"), f"{flag}={v}"])
      for flag, values in {
        "--road": ["curb", "curb:nan", "curb:1e300", "bump:0.1,0", "iso8608:Z", "x:1", ""],
        "--speed": ["nan", "inf", "-1", "0", "1e300", "x"],
        "--compare": ["wood"],
        "--sweep": ["speed", "speed=1:2:0", "speed=1:2:1e9", "mass=1:2:3", "speed=nan:1:3"],
        "--json": ["{dir}", "", "{nofolder}"],
        "--plot": ["{tmp}/p.bmp", "{dir}", "{nofolder}.png", ""],
        "--gif": ["{tmp}/a.png", "{dir}", "{nofolder}.gif", ""],
    }.items() for v in values],
]


@pytest.fixture
def where(tmp_path: Path) -> dict[str, str]:
    (tmp_path / "dir").mkdir()
    text = tmp_path / "text.toml"
    text.write_text("this is = not [the file] you are looking for\n")
    return {"tmp": str(tmp_path), "dir": str(tmp_path / "dir"),
            "missing": str(tmp_path / "missing.toml"),
            "nofolder": str(tmp_path / "no" / "such"), "text": str(text)}


@pytest.mark.parametrize("argv", [c[1] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_flag_value_is_one_line_exit_2(argv: list[str], where: dict[str, str],
                                           capsys: pytest.CaptureFixture[str]) -> None:
    args = [a.format(**where) for a in argv]
    try:
        rc = main(args)
    except SystemExit as exc:  # argparse's own errors
        rc = int(exc.code or 0)
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1, (rc, err)
    assert lines[0].startswith("inwheel"), lines[0]
    assert out == "", out
    left = sorted(os.listdir(where["tmp"]))
    assert left == ["dir", "text.toml"], left  # nothing written


def test_every_subcommand_is_in_the_table() -> None:
    """A new command or flag should get its bad values here too."""
    import argparse

    from inwheel.cli import build_parser

    def commands(p: argparse.ArgumentParser, prefix: str = "") -> set[str]:
        out: set[str] = set()
        for a in p._actions:
            if isinstance(a, argparse._SubParsersAction):
                for name, sp in a.choices.items():
                    sub = commands(sp, f"{prefix}{name} ")
                    out |= sub or {f"{prefix}{name}"}
        return out

    tested = {" ".join(w for w in c[1][:2] if not w.startswith(("-", "{", "/")))
              for c in CASES}
    tested |= {c[1][0] for c in CASES}
    missing = {c for c in commands(build_parser()) if c not in tested} - {"doctor"}
    assert missing == set()
