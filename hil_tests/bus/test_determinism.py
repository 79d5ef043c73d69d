"""Virtual time is deterministic: same network and seed, byte-identical bus logs, under load."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import can
import pytest

from bench.demo import run_demo

NODES = 16
DURATION_S = 1.0


def run_network(tmp_path: Path, name: str, seed: int = 7) -> bytes:
    log = tmp_path / f"{name}.log"
    result = run_demo(NODES, DURATION_S, seed=seed, log_path=log, workdir=tmp_path)
    assert result.node_exit_codes == [0] * NODES
    assert result.report["departures"] == []
    assert len(result.report["lines"]["demo"]["per_sender"]) == NODES
    return log.read_bytes()


@pytest.mark.slow
def test_sixteen_processes_give_identical_logs_even_beside_a_cpu_hog(tmp_path: Path) -> None:
    first = run_network(tmp_path, "first")
    second = run_network(tmp_path, "second")
    hog = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        loaded = run_network(tmp_path, "loaded")
    finally:
        hog.kill()
        hog.wait()
    assert first == second == loaded
    frames = list(can.LogReader(tmp_path / "first.log"))
    # 16 nodes x 2 messages x 250 Hz, less the frames whose first release falls late in 1 s.
    assert 7900 <= len(frames) <= 8000
    assert len({m.arbitration_id for m in frames}) == 2 * NODES


@pytest.mark.slow
def test_another_seed_gives_another_log(tmp_path: Path) -> None:
    assert run_network(tmp_path, "a", seed=1) != run_network(tmp_path, "b", seed=2)
