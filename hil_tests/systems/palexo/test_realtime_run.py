"""A PALExo run paced by the wall clock: the traffic of the virtual run (the same messages, as
many of each), bus time never ahead of the wall clock, the lag its receivers saw reported, and
a limit on it judged (statistical bounds only: the machine is shared). The frames themselves
are the virtual run's only where every participant kept up: the bus does not wait for a late
one (hil_tests/bus/test_late_participant.py)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from bench.systems.palexo import scenarios as palexo
from bench.systems.palexo.system import Setup, run_network
from bench.systems.request import RunRequest
from hil_tests.helpers import traffic_against


@pytest.mark.realtime
def test_a_realtime_run_logs_the_traffic_of_the_virtual_run(tmp_path: Path) -> None:
    runs = {}
    for clock in ("virtual", "realtime"):
        workdir = tmp_path / clock
        workdir.mkdir()
        runs[clock] = run_network(Setup("swing", "swing_following", duration_s=1.0,
                                        clock=clock), workdir)
    paced = runs["realtime"]
    assert_same_traffic(paced, runs["virtual"])
    assert paced.kernel["clock"] == "realtime"
    # paced by the wall clock: never faster than it; and not far behind what this machine can
    # do, measured in this test by the same network unpaced (the virtual run): on this 2-core
    # VM that is itself 0.5-1.4x real time, depending on what the machine is doing
    capacity = min(1.0, runs["virtual"].realtime_factor)
    assert 0.5 * capacity < paced.realtime_factor <= 1.01, (paced.realtime_factor, capacity)
    lag = paced.kernel["delivery_lag_us"]
    assert lag["frames"] > 1000 and 0 <= lag["p50"] <= lag["p99"] <= lag["max"]
    master = paced.kernel["receiver_lag_us"]["Master"]  # where it read them, per line
    assert set(master) == {"palexo.left", "palexo.right"}
    assert all(0 <= x["p50"] <= x["p99"] <= x["max"] for x in master.values())


def assert_same_traffic(paced: Any, virtual: Any) -> None:
    """Every message of the virtual run, never more of one (a late ISR runs once for the
    periods it missed, it does not burst), and a message short of frames only where the run
    reports participants that were late: how many frames are short, and how many moved, is
    the machine's moment (this network's Python needs 1.35-1.6 CPU s per bus second, and its
    steps take 0.1-2 ms of wall time: docs/performance.md)."""
    counts, exact = traffic_against(paced.log_path, virtual.log_path)
    assert all(mine > 0 for mine, _ in counts.values()), counts
    assert all(mine <= theirs + 1 for mine, theirs in counts.values()), counts
    late = sum(s["overruns"] for s in paced.kernel["participant_steps_us"].values())
    short = sum(theirs - mine for mine, theirs in counts.values() if mine < theirs)
    assert short == 0 or late > 0, (short, late, exact)


@pytest.mark.realtime
def test_a_realtime_verdict_reports_the_delivery_lag(tmp_path: Path) -> None:
    verdict = palexo.friction(RunRequest(tmp_path, 2.0, clock="realtime"))  # 1 s settles
    lag = next(m for m in verdict.measurements if m.name.startswith("delivery lag"))
    assert lag.unit == "ms" and lag.value >= 0
    (tmp_path / "virtual").mkdir()
    virtual = palexo.friction(RunRequest(tmp_path / "virtual", 2.0))
    assert not any(m.name.startswith("delivery lag") for m in virtual.measurements)


@pytest.mark.realtime
def test_a_realtime_run_that_misses_its_lag_limit_fails_naming_the_lag(tmp_path: Path) -> None:
    report = tmp_path / "report.json"
    done = subprocess.run(  # a limit no machine meets: the verdict must fail on the lag alone
        [sys.executable, "-m", "bench", "run", "palexo-friction", "--clock", "realtime",
         "--duration", "4", "--max-lag", "0.000001", "--report", str(report)],
        capture_output=True, text=True, timeout=120)
    assert done.returncode == 1, done.stdout + done.stderr
    data = json.loads(report.read_text())
    # (the network's Python cannot keep 2 CPUs' pace: its master's late steps fail the
    # bus-time rows too on this machine, docs/performance.md; the lag rows fail on any)
    lags = {m["name"]: m for m in data["measurements"] if m["name"].startswith("delivery lag")}
    assert list(lags) == ["delivery lag at the receivers (p99)",
                          "delivery lag at the receivers on palexo.left (p99)",
                          "delivery lag at the receivers on palexo.right (p99)"]
    for lag in lags.values():
        assert lag["passed"] is False and lag["high"] == pytest.approx(4e-6)
        assert "--max-lag" in lag["note"]
    bad = subprocess.run([sys.executable, "-m", "bench", "run", "palexo-friction", "--max-lag",
                          "0"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "--max-lag 0: give a fraction" in bad.stderr
