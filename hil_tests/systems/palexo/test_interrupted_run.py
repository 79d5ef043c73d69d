"""A run that is interrupted keeps what it had, and a run whose parent is killed leaves
nothing running: SIGINT, SIGTERM and SIGHUP end ``hil-bench run`` with its log up to the
interruption, a report marked incomplete and one line on stderr (exit 130); SIGKILL of the
parent ends all of its processes within two seconds, one per board or packed."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from bench.decode.logs import read_frames
from hil_tests.helpers import still_running_after, wait_for_bus_time

pytestmark = pytest.mark.slow
# the fork server, kernel, plant, host, and the 16 boards: the 15 C nodes in one process and
# the master, Python, in another (packed, the default, on the one CPU of a virtual-time run),
# or each in its own (--placement per-board)
PROCESSES = {"packed": 6, "per-board": 20}


def start_run(tmp_path: Path, *extra: str) -> tuple[subprocess.Popen[str], Path]:
    private = tmp_path / "bus"
    private.mkdir(mode=0o700)
    sock = private / "kernel.sock"
    run = subprocess.Popen(
        [sys.executable, "-m", "bench", "run", "palexo-friction", "--duration", "60",
         "--socket", str(sock), *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, env={**os.environ, "TMPDIR": str(tmp_path)})  # its temporary files stay here
    return run, sock


def finish(run: subprocess.Popen[str], timeout: float) -> tuple[str, str]:
    """The run's output once it exits; if it does not within ``timeout``, fail with the stack
    of each of its threads (``hil-bench`` prints them on SIGUSR1) instead of a bare timeout."""
    try:
        return run.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        run.send_signal(signal.SIGUSR1)
        time.sleep(1.0)  # only on the way to failing: time for the stacks to be written
        run.kill()
        _, err = run.communicate()
        raise AssertionError(f"the run did not end within {timeout:g} s:\n{err}") from None


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_an_interrupted_run_keeps_its_log_and_an_incomplete_report(
        tmp_path: Path, signum: signal.Signals) -> None:
    log, report = tmp_path / "run.blf", tmp_path / "run.json"
    run, sock = start_run(tmp_path, "--log", str(log), "--report", str(report))
    try:
        wait_for_bus_time(run, sock, 0.5, lambda: str(run.communicate()))
        children = psutil.Process(run.pid).children(recursive=True)
        assert len(children) == PROCESSES["packed"]
        run.send_signal(signum)
        out, err = finish(run, timeout=60)
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
    assert run.returncode == 130, err
    name = signal.Signals(signum).name
    assert err.splitlines() == [line for line in err.splitlines() if line.strip()]
    assert err.splitlines()[-1].startswith(f"palexo-friction: interrupted by {name} at ")
    assert "kept log" in err and "marked incomplete" in err and out == ""
    data = json.loads(report.read_text())
    assert data["complete"] is False and data["interrupted_by"] == name
    assert 0.5 <= data["bus_s"] < 60
    frames = read_frames(log)  # a whole BLF (not truncated) up to the interruption
    assert frames and 0.4 < max(m.timestamp for m in frames) <= data["bus_s"]
    assert not [c for c in children if c.is_running() and c.status() != psutil.STATUS_ZOMBIE]


@pytest.mark.parametrize("placement", sorted(PROCESSES))
def test_killing_the_parent_ends_every_process_it_started(tmp_path: Path,
                                                          placement: str) -> None:
    run, sock = start_run(tmp_path, "--placement", placement)
    try:
        wait_for_bus_time(run, sock, 0.2, lambda: str(run.communicate()))
        children = psutil.Process(run.pid).children(recursive=True)
        assert len(children) == PROCESSES[placement]
        run.kill()
        run.wait(timeout=10)
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
    alive = still_running_after(children, 2)
    names = [c.name() for c in alive if c.is_running()]
    for child in alive:
        with contextlib.suppress(psutil.NoSuchProcess):
            child.kill()
    assert not alive, names
    # the kernel died by SIGKILL too: its socket and the run's temporary files are left, with
    # nobody to remove them; the test does
    sock.unlink(missing_ok=True)
    for path in tmp_path.glob("hil-*"):
        shutil.rmtree(path)
