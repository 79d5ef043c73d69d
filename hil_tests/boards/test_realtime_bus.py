"""A board on a real python-can bus in real time (statistical timing bounds only)."""

from __future__ import annotations

import itertools
import os
import statistics
import subprocess
import sys
import threading

import can
import pytest

from firmware_emulators.boards import F28335, Board
from firmware_emulators.firmware.sampler import setup as sampler
from firmware_emulators.realtime import WallClockNode


def run_board_on(channel_spec: str, observer: can.BusABC, seconds: float) -> list[can.Message]:
    node = WallClockNode("rt-board")
    board = Board(F28335, node, {"A": channel_spec}, params={"node_id": "1"})
    sampler(board)
    frames: list[can.Message] = []
    stop = threading.Event()

    def collect() -> None:
        while not stop.is_set():
            msg = observer.recv(0.05)
            if msg is not None:
                frames.append(msg)

    collector = threading.Thread(target=collect, daemon=True)
    collector.start()
    try:
        node.run(seconds)
    finally:
        node.close()
        stop.set()
        collector.join(5)
    return frames


# The machine's own floor, measured beside the board: a bare loop that sleeps to every 4 ms
# of the wall clock in a process of its own, and prints how late each wake was (seconds).
BARE_LOOP = """
import sys, time
start, late = time.monotonic(), []
for k in range(1, int(float(sys.argv[1]) / 0.004)):
    target = start + k * 0.004
    delay = target - time.monotonic()
    if delay > 0:
        time.sleep(delay)
    late.append(time.monotonic() - target)
print(" ".join(f"{x:.6f}" for x in late))
"""


def p99(values: list[float]) -> float:
    ordered = sorted(values)
    return ordered[int(len(ordered) * 0.99)]


@pytest.mark.realtime
def test_a_board_on_a_python_can_virtual_bus_keeps_its_period() -> None:
    # 5 s, so that a p99 is a statistic (over 1 s, 249 periods, it was the third-worst one);
    # and the bound is the machine's own, measured at the same time: this VM stalls a process
    # for 10-20 ms about once a second (a bare sleep loop shows it: p99 lateness 1.5-11.8 ms
    # over 1 s runs, here), which no code in the board can avoid
    bare = subprocess.Popen([sys.executable, "-c", BARE_LOOP, "5.0"], stdout=subprocess.PIPE,
                            text=True)
    with can.Bus(interface="virtual", channel="hil-rt-test") as observer:
        frames = run_board_on("virtual:hil-rt-test", observer, 5.0)
    floor = p99([float(x) for x in bare.communicate(timeout=30)[0].split()])
    assert {m.arbitration_id for m in frames} == {0x181}
    # 1249 periods in 5 s (first ISR at 4 ms); a period the wall clock already passed when the
    # node got the CPU is lost, as a timer interrupt would be: on a loaded machine some are.
    assert 625 <= len(frames) <= 1249, f"{len(frames)} frames"
    periods = [b.timestamp - a.timestamp for a, b in itertools.pairwise(frames)]
    median = statistics.median(periods)
    assert median == pytest.approx(0.004, abs=0.0005), f"median period {median * 1e3:.3f} ms"
    jitter = p99([abs(x - 0.004) for x in periods])
    # within one period, beyond what the machine itself loses to its stalls at both ends of a
    # period (each end is a wake that may be late by as much as the bare loop's)
    assert jitter < 0.004 + 2 * floor, f"p99 jitter {jitter * 1e3:.3f} ms, floor " \
        f"{floor * 1e3:.3f} ms"
    counters = [m.data[5] for m in frames]
    assert all((b - a) % 256 == 1 for a, b in itertools.pairwise(counters))


def test_a_wall_clock_run_is_the_half_open_interval_up_to_its_end(
        monkeypatch: pytest.MonkeyPatch) -> None:
    # on a scripted wall clock, where every sleep ends exactly on its deadline (the end too:
    # the case that fired a timer due at the end), a 4 ms task in a 40 ms run runs 9 times
    # (4..36 ms) and a timer due at the end does not fire
    node = WallClockNode("rt-interval")
    wall = [0]
    monkeypatch.setattr(node, "_wall_ns", lambda: wall[0])
    monkeypatch.setattr("firmware_emulators.realtime.time.sleep",
                        lambda s: wall.__setitem__(0, wall[0] + round(s * 1e9)))
    fired: list[tuple[str, int]] = []
    node.call_every(4_000_000, lambda: fired.append(("period", node.now)))
    node.call_at(40_000_000, lambda: fired.append(("at the end", node.now)))
    node.call_at(39_000_000, lambda: fired.append(("before the end", node.now)))
    node.run(0.040)
    assert [t for what, t in fired if what == "period"] == [4_000_000 * k for k in range(1, 10)]
    assert ("before the end", 39_000_000) in fired
    assert wall[0] == 40_000_000 and all(what != "at the end" for what, _ in fired)


@pytest.mark.vcan
@pytest.mark.skipif(not os.path.exists("/sys/class/net/vcan0"),
                    reason="needs a vcan0 interface; this machine's kernel has no SocketCAN "
                    "(CONFIG_CAN is not set). The virtual-bus test covers the same code path.")
def test_a_board_on_socketcan_vcan0() -> None:
    with can.Bus(interface="socketcan", channel="vcan0") as observer:
        frames = run_board_on("socketcan:vcan0", observer, 0.5)
    assert len(frames) > 100 and {m.arbitration_id for m in frames} == {0x181}


def test_emulate_on_a_real_bus_runs_and_reports_bad_interfaces() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "firmware_emulators", "--board", "f28335", "--firmware",
         "sampler", "--can", "A=virtual:lonely", "--duration", "0.2"],
        capture_output=True, text=True, timeout=60,
    )
    assert done.returncode == 0 and "runs in real time on virtual:lonely" in done.stdout
    bad = subprocess.run(
        [sys.executable, "-m", "firmware_emulators", "--board", "f28335", "--firmware",
         "sampler", "--can", "A=nosuchinterface:x", "--duration", "0.2"],
        capture_output=True, text=True, timeout=60,
    )
    assert bad.returncode == 2 and "cannot open python-can bus" in bad.stderr
    assert "Traceback" not in bad.stderr
