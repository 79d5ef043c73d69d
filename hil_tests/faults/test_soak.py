"""The soak's short version: a minute of bus time of the PALExo network with both lines above
60 % load (benchmarks/bench_soak.py; the long one, 10 minutes, is in docs/performance.md).
Nothing is lost, nobody leaves, and every process's memory and file descriptors stay flat."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SOAK = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_soak.py"
BUS_S = 60.0


def test_a_minute_at_sixty_percent_loses_nothing_and_stays_flat(tmp_path: Path) -> None:
    out = tmp_path / "soak.json"
    subprocess.run([sys.executable, str(SOAK), "--bus-seconds", str(BUS_S), "--sample", "2",
                    "--json", str(out)], check=True, timeout=900, capture_output=True)
    result = json.loads(out.read_text())
    frames = result["frames"]
    assert min(frames["load_percent"].values()) >= 60
    assert frames["accounted"] and not frames["left_early"] and frames["rx_dropped"] == 0
    assert min(frames["transmitted"].values()) > 2_000 * BUS_S  # the lines did carry it
    processes = result["processes"]
    assert {"kernel", "plant", "host"} <= set(processes)
    for name, p in processes.items():
        assert p["fds_min"] == p["fds_max"], name  # no socket or file left open per cycle
        # the plant keeps its truth (every signal at 1 kHz, for the scenario's measures): its
        # memory grows with bus time by design; everything else stays within a few MB
        limit = 1.0 * BUS_S if name == "plant" else 5.0
        assert p["rss_growth_mb"] <= limit, (name, p)
