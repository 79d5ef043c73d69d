"""TRANSP in real time: on the bench's kernel paced by the wall clock (the traffic of the
virtual run; the host's loop and its receivers' lag reported, statistical bounds only), and
the same host program driving six joint nodes over python-can's ``udp_multicast`` between
processes, the boards on ``hil-bench emulate --can A=udp_multicast:GROUP``."""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bench.systems.machine import MachineOptions
from bench.systems.request import RunRequest
from bench.systems.transp.scenarios import walk
from bench.systems.transp.system import TranspSetup, run_transp
from firmware_emulators.firmware.transp.network import NODE_IDS, NODES
from hil_tests.helpers import traffic_against

pytestmark = [pytest.mark.realtime, pytest.mark.timeout(300)]


def test_a_realtime_walk_logs_the_virtual_frames_and_reports_the_host_loop(tmp_path: Path):
    (tmp_path / "rt").mkdir()
    (tmp_path / "virtual").mkdir()
    verdict = walk(RunRequest(tmp_path / "rt", 4.0, clock="realtime"), mode="exo-off",
                   cadence=100.0)
    virtual = run_transp(TranspSetup("exo-off", 100.0, duration_s=4.0), tmp_path / "virtual")
    counts, _ = traffic_against(tmp_path / "rt" / "run.blf", virtual.log_path)
    assert all(mine > 0 for mine, _ in counts.values()), counts  # every message of it
    measured = {m.name: m for m in verdict.measurements}
    factor = measured["real-time factor"].value
    assert 0 < factor <= 1.01
    lag = measured["delivery lag at the receivers (p99)"]
    assert lag.unit == "ms" and lag.value >= 0
    # the host keeps its own pace, on its clock and on the bus alike: never faster than its
    # 2 ms cycle, and, the bus waiting for nobody, slower where this machine could not keep a
    # Python loop at 500 Hz (a loaded CI machine: 3.5 ms at the median once); its frames carry
    # the pace it kept, not one the bus imposed (the bus-time mean against its own median)
    median = measured["host loop period on the host's clock (median)"].value
    period = measured["host loop period"].value
    assert median >= 0.7 * 2.0 and period >= 2.0 - 1e-3, (median, period)
    assert abs(period - median) <= 0.5 * median, (median, period, factor)


def test_a_walk_on_udp_multicast_passes_its_verdict(tmp_path: Path):
    # ``hil-bench run transp-walk --mode exo-off --bus transp=udp_multicast:GROUP``: the line
    # on a python-can bus (udp_multicast between processes: this machine's kernel has no
    # SocketCAN), the six joint nodes on the real-time board runner in one process for the bus
    # (packed by bus), the host a python-can program on the same bus. Timing is the host's;
    # misses are judged as a share of the cycles. Exo-off, because its verdict is the
    # network's timing alone, which held even beside a process spinning on one of the two
    # CPUs. The transparent walk passes too at a quiet moment, but its claims (the wearer's
    # torque against an exo-off run) are then the machine's as much as the law's: with that
    # spinning process, the hip's ratio was 0.63 against its 0.5 (docs/performance.md).
    group = f"239.75.{os.getpid() % 250 + 1}.{random.randint(1, 250)}"
    machine = MachineOptions(buses={"transp": f"udp_multicast:{group}"})
    verdict = walk(RunRequest(tmp_path, clock="realtime", machine=machine), mode="exo-off")
    assert verdict.passed, "\n".join(f"{m.name}: {m.value:g} ({m.limits}) {m.note}"
                                      for m in verdict.failures())
    measured = {m.name: m for m in verdict.measurements}
    assert "udp_multicast" in measured["lines on python-can buses (timing: the host's "
                                       "timestamps, no wire model)"].note
    for name in ("joint nodes: ISR overruns",
                 "host cycles late"):
        assert "real time: at most 1%" in measured[name].note and measured[name].limited
    packed = sorted(path.name for path in tmp_path.glob("boards-*-on-buses.json"))
    assert packed == ["boards-1-on-buses.json"]  # one process for the bus's six boards
    assert len(json.loads((tmp_path / packed[0]).read_text())["boards"]) == len(NODES)


def held_inputs(node: str) -> list[str]:
    """A bench-top fixture: the potentiometer at 1.6 V (11.3 deg), the bridges and monitors
    at mid-scale (zero), the ankle's insole loaded."""
    volts = {"pot": 1.6, "torque": 1.5, "current_monitor": 1.5, "speed_monitor": 1.5}
    if node.startswith("Ankle"):
        volts.update(fsr_heel=0.6, fsr_toe=0.3)
    return [arg for pin, v in volts.items() for arg in ("--param", f"signal.{node}.{pin}={v}")]


def test_the_same_host_drives_the_joint_nodes_over_udp_multicast(tmp_path: Path):
    group = f"239.74.{os.getpid() % 250 + 1}.{random.randint(1, 250)}"
    boards = [subprocess.Popen(
        [sys.executable, "-m", "bench", "emulate", "--board", "f28335", "--firmware",
         "transp-joint", "--name", node, "--node-id", str(NODE_IDS[node]), "--can",
         f"A=udp_multicast:{group}", "--duration", "20", "--report",
         str(tmp_path / f"{node}.json"), *held_inputs(node)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for node in NODES]
    try:
        for board in boards:
            assert board.stdout is not None and board.stderr is not None
            line = board.stdout.readline()
            if "runs in real time on" not in line:
                board.kill()
                pytest.fail(f"a board did not start on udp_multicast: {line}"
                            f"{board.stderr.read()}")
        host = subprocess.run(
            [sys.executable, "-m", "bench.systems.transp.host", "--interface",
             "udp_multicast", "--channel", group, "--mode", "transparent", "--duration", "3",
             "--log", str(tmp_path / "host.npz")], capture_output=True, text=True, timeout=60)
        assert host.returncode == 0, host.stderr
    finally:
        for board in boards:
            board.terminate()
        outputs = [board.communicate(timeout=30) for board in boards]
    assert all(board.returncode == 0 for board in boards), outputs
    log = dict(np.load(tmp_path / "host.npz"))
    cycles = len(log["t"])
    # 500 Hz for 3 s, less the ticks seven busy processes on two cores lose: a node that gets
    # the CPU after its tick has passed loses it, as a timer interrupt would (1083 of 1500
    # here; the nodes' clocks are not synchronised, so about half the cycles are late)
    assert cycles >= 0.4 * 3 * 500, cycles
    assert 0 <= log["late"] < cycles
    # never faster than the nodes sample (a cycle waits for all six), and as slow as the
    # cycle count allows: 2.3-2.4 ms median here on a quiet machine, 2.8 ms in a CI run
    periods = np.diff(log["wall"]) * 1e3
    assert 1.9 <= np.median(periods) <= 2.0 / 0.4, np.median(periods)
    assert np.allclose(log["left_knee_angle"], 11.33, atol=0.1)  # 1.6 V through the ADC
    assert np.allclose(log["right_ankle_sensor"], 0.0, atol=0.05)
    for node in NODES:
        report = json.loads((tmp_path / f"{node}.json").read_text())
        assert report["can"]["A"]["received"] >= 0.5 * cycles, (node, report["can"]["A"])
