"""A KNEE run recorded to Rerun: the GUI link's telemetry under its own entity path, one row
per frame the host received, with the four fuzzy firing strengths, next to the CAN signals."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from bench.record.readback import rows_per_entity
from hil_tests.systems.knee import failed_rows, only_the_estimate_failed

pytestmark = pytest.mark.timeout(240)


def test_knee_walk_records_the_serial_telemetry_and_the_fuzzy_firing(tmp_path):
    rrd, gui = tmp_path / "walk.rrd", tmp_path / "gui.csv"
    done = subprocess.run(
        [sys.executable, "-m", "bench", "run", "knee-walk", "--cadence", "120", "--duration", "3",
         "--record", str(rrd), "--gui-log", str(gui), "--report", str(tmp_path / "r.json")],
        capture_output=True, text=True, timeout=200)
    assert done.returncode == 1, done.stdout + done.stderr  # the estimate (package docstring)
    measured = json.loads((tmp_path / "r.json").read_text())["measurements"]
    assert only_the_estimate_failed(measured), failed_rows(measured)
    frames = len(gui.read_text().splitlines()) - 1  # the CSV's header
    rows = rows_per_entity(rrd)
    serial = {path: n for path, n in rows.items() if path.startswith("/serial/gui/")}
    firing = {path: n for path, n in serial.items() if "/fuzzy/" in path}
    assert sorted(firing) == [f"/serial/gui/fuzzy/firing{i}" for i in range(1, 5)]
    assert set(serial.values()) == {frames} and 295 <= frames <= 300  # 100 Hz over 3 s
    assert {"/serial/gui/reference_mm", "/serial/gui/hip_left_deg"} <= set(serial)
    commands = [n for path, n in rows.items() if path.startswith("/can/knee/") and
                "EhaCommand" in path]
    assert commands and min(commands) >= 2900  # every 1 ms
