"""A real optimization process is killed (SIGKILL) while it runs and is resumed: no completed
evaluation is lost or redone, and the run ends exactly where an uninterrupted run ends."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import small_raw, write_design
from inwheel.design import load_design
from inwheel.optimize.history import RunStore
from inwheel.optimize.runners import resume_run, start_run

BUDGET = 70


def _count(db: Path) -> int:
    if not db.exists():
        return 0
    try:
        con = sqlite3.connect(db, timeout=5)
        try:
            return int(con.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0])
        finally:
            con.close()
    except sqlite3.Error:
        return 0


def _rows(db: Path) -> list[tuple[int, float, bytes]]:
    with RunStore.open(db, readonly=True) as st:
        return [(e.index, e.cost, e.u.tobytes()) for e in st.evaluations()]


@pytest.mark.parametrize("algorithm", ["cmaes"])
def test_sigkill_then_resume(tmp_path: Path, algorithm: str) -> None:
    design = write_design(tmp_path / "d.toml", small_raw(algorithm=algorithm, budget=BUDGET))
    db = tmp_path / "run.db"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "inwheel.cli", "optimize", str(design),
                             "--out", str(db), "--quiet"], cwd=tmp_path, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True)
    try:
        t0 = time.monotonic()
        while _count(db) < 20:
            assert proc.poll() is None, proc.stderr.read().decode() if proc.stderr else ""
            assert time.monotonic() - t0 < 120, "the run did not start"
            time.sleep(0.02)
        seen = _count(db)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == -signal.SIGKILL
    after_kill = _rows(db)
    n_killed = len(after_kill)
    assert seen <= n_killed < BUDGET, "the kill must land mid-run"
    assert [r[0] for r in after_kill] == list(range(n_killed))
    with RunStore.open(db, readonly=True) as st:
        assert st.sessions()[-1].reason is None          # the killed session never ended

    res = resume_run(db)
    rows = _rows(db)
    assert rows[:n_killed] == after_kill                 # nothing lost, nothing redone
    with RunStore.open(db, readonly=True) as st:
        sessions = {i: s for i, _, s in st.finished_at()}
    assert all(sessions[i] == 1 for i in range(n_killed))
    assert all(sessions[i] == 2 for i in range(n_killed, BUDGET))

    full = start_run(load_design(design), tmp_path / "full.db")
    assert res.evaluations == full.evaluations == BUDGET
    assert rows == _rows(tmp_path / "full.db")            # point for point, bit for bit
    assert res.best.cost == full.best.cost
    assert res.chosen.index == full.chosen.index
