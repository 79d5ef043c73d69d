"""The benchmark report's smoke test: every benchmark runs against its peer and gives numbers,
every figure is drawn. No timing limit is asserted (speed is for the benchmarks to say)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SECTIONS = {"boards": "realtime_factor", "saturated": "frames_per_wall_s",
            "load": "wall_per_bus_s", "decode": "bench_s", "recorder": "columnar_samples_per_s",
            "lag": "client_p99_ms"}


def test_the_quick_report_runs_every_benchmark_and_draws_every_figure(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "report.py"), "--quick",
                           "--out", str(tmp_path)], capture_output=True, text=True, timeout=600,
                          cwd=ROOT)
    assert done.returncode == 0, done.stdout + done.stderr
    results = json.loads((tmp_path / "benchmark-report.json").read_text())
    assert set(results) == set(SECTIONS)
    for section, key in SECTIONS.items():
        values = [row[key] for row in results[section]]
        assert values and all(math.isfinite(v) and v > 0 for v in values), (section, values)
    assert {r["placement"] for r in results["boards"]} == {"per-board", "packed"}
    assert all(r["peer_s"] > 0 for r in results["decode"])
    report = (tmp_path / "report.md").read_text()
    for section in SECTIONS:
        figure = tmp_path / "figures" / f"bench_{section}.png"
        assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", section
        assert f"figures/bench_{section}.png" in report
    assert "python benchmarks/report.py --quick" in report
