"""A PALExo run paced by the wall clock: the same bus traffic as in virtual time (every instant
is still completed in order), bus time never ahead of the wall clock, and the delivery lag
reported (statistical bounds only: the machine is shared)."""

from __future__ import annotations

import filecmp
import json
import subprocess
import sys
from pathlib import Path

import pytest

from bench.systems.palexo import scenarios as palexo
from bench.systems.palexo.system import Setup, run_network
from bench.systems.request import RunRequest


@pytest.mark.realtime
def test_a_realtime_run_logs_the_same_frames_as_the_virtual_run(tmp_path: Path) -> None:
    runs = {}
    for clock in ("virtual", "realtime"):
        workdir = tmp_path / clock
        workdir.mkdir()
        runs[clock] = run_network(Setup("swing", "swing_following", duration_s=1.0,
                                        clock=clock), workdir)
    assert filecmp.cmp(runs["virtual"].log_path, runs["realtime"].log_path, shallow=False)
    paced = runs["realtime"]
    assert paced.kernel["clock"] == "realtime"
    # paced by the wall clock: never faster than it; and not far behind what this machine can
    # do, measured in this test by the same network unpaced (the virtual run): on this 2-core
    # VM that is itself 0.5-1.4x real time, depending on what the machine is doing
    capacity = min(1.0, runs["virtual"].realtime_factor)
    assert 0.5 * capacity < paced.realtime_factor <= 1.01, (paced.realtime_factor, capacity)
    lag = paced.kernel["delivery_lag_us"]
    assert lag["frames"] > 1000 and 0 <= lag["p50"] <= lag["p99"] <= lag["max"]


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
    failed = [m for m in data["measurements"] if m["passed"] is False]
    assert [m["name"] for m in failed] == ["delivery lag behind the wall clock (p99)"]
    assert failed[0]["high"] == pytest.approx(4e-6) and "--max-lag" in failed[0]["note"]
    bad = subprocess.run([sys.executable, "-m", "bench", "run", "palexo-friction", "--max-lag",
                          "0"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "--max-lag 0: give a fraction" in bad.stderr
