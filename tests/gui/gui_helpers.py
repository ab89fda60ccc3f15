"""Starting and stopping a real ``inwheel gui`` server for the browser tests."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src"


def gui_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(SRC), *(p for p in env.get("PYTHONPATH", "")
                                                     .split(os.pathsep) if p)])
    return env


def start_server(folder: Path, *extra: str) -> tuple[subprocess.Popen[str], str]:
    """``inwheel gui --port 0 --no-browser`` in ``folder``; (process, URL)."""
    proc = subprocess.Popen([sys.executable, "-m", "inwheel.cli", "gui", "--port", "0",
                             "--no-browser", *extra], cwd=folder, env=gui_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    t0 = time.monotonic()
    line = proc.stdout.readline()
    m = re.search(r"(http://\S+)", line)
    if m is None:
        proc.kill()
        err = proc.stderr.read() if proc.stderr else ""
        pytest.fail(f"the server did not start in {time.monotonic() - t0:.1f} s: {line!r} "
                    f"{err!r}")
    return proc, m.group(1)


def stop_server(proc: subprocess.Popen[str]) -> tuple[int, str]:
    """Ctrl-C for the server; (exit code, its output after the start line)."""
    proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        pytest.fail(f"the server did not stop on SIGINT: {err}")
    return proc.returncode, out + err


