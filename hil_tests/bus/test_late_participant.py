"""Real time: the bus does not wait for a late participant. One whose every step takes 5 ms of
wall time against its 1 ms period (sleeping, or computing on its CPU) misses its own wakes,
counted as its overruns, and the frames the others send reach their receiver as soon as without
it: the receiver's lag, measured where it reads each frame, keeps its p99 within 1 ms of the
same network's without the late one (for the computer, the same network beside the same busy
loop off the bus: the CPU it takes is the machine's share, not the bus's). In virtual time the
same network is unchanged: it waits for everybody, exactly (the pinned logs of the seed
scenarios, hil_tests/log_pins.py).

Statistical bounds only (p99s of a 2 s run; the machine's own moment moves them).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from bench.bus.server.launcher import KernelProcess
from hil_tests.conftest import KernelFactory

RUN_NS = 2_000_000_000
SENDERS = ("0x101", "0x102", "0x103")


def network(start_kernel: KernelFactory, late: str | None,
            hog: bool = False) -> dict[str, object]:
    """Three 1 ms senders and a receiver, with one late participant or none (and a busy loop
    off the bus, ``hog``); the kernel's report."""
    kernel: KernelProcess = start_kernel(clock="realtime", participants=4 + bool(late),
                                         until_ns=RUN_NS)
    socket = str(kernel.socket_path)
    roles = [[sys.executable, "-m", "hil_tests.bus.step_nodes", "receiver", "rx", socket]]
    roles += [[sys.executable, "-m", "firmware_emulators.periodic_node", "--name", f"s{i}",
               "--line", "test.line", "--ids", can_id, "--period-us", "1000", "--socket",
               socket] for i, can_id in enumerate(SENDERS)]
    if late:
        roles.append([sys.executable, "-m", "hil_tests.bus.step_nodes", late, "late", socket])
    root = Path(__file__).resolve().parents[2]
    children = [subprocess.Popen(cmd, cwd=root, stderr=subprocess.PIPE) for cmd in roles]
    loops = [subprocess.Popen([sys.executable, "-m", "hil_tests.bus.step_nodes", "hog", "-",
                               "-"], cwd=root)] if hog else []
    try:
        kernel.wait(120)
        for child in children:
            _, err = child.communicate(timeout=60)
            assert child.returncode == 0, err.decode()
    finally:
        for child in children + loops:
            if child.poll() is None:
                child.kill()
                child.wait()
    return kernel.report()  # type: ignore[return-value]


def receiver_p99_us(report: dict[str, object]) -> float:
    lag = report["receiver_lag_us"]["rx"]["test.line"]  # type: ignore[index]
    assert lag["frames"] > 0.5 * 3 * RUN_NS / 1e6  # most frames of the three senders
    return float(lag["p99"])


@pytest.mark.realtime
@pytest.mark.parametrize("late", ["sleeper", "computer"])
def test_a_late_participant_misses_its_own_wakes_and_delays_nobody(
        start_kernel: KernelFactory, late: str) -> None:
    alone = network(start_kernel, None, hog=late == "computer")
    with_late = network(start_kernel, late)
    steps = with_late["participant_steps_us"]["late"]  # type: ignore[index]
    assert steps["p50"] >= 4_900  # its steps take their 5 ms
    # each step ends past its next wake (an overrun), and covers about five of its 1 ms
    # periods: its timer runs once for them, four skipped (some 1600 in 2 s)
    assert steps["overruns"] >= 0.9 * steps["steps"]
    assert steps["skipped_periods"] >= 3 * steps["steps"]
    assert receiver_p99_us(with_late) <= receiver_p99_us(alone) + 1_000, (alone, with_late)
    if late == "computer":
        return  # it holds one of the two CPUs: the others' steps wait for the other one
    for name in ("s0", "s1", "s2"):  # the on-time senders were not made late by it: their
        # overruns are the machine's, as many as in the same network without it (+1 %)
        on_time = with_late["participant_steps_us"][name]  # type: ignore[index]
        before = alone["participant_steps_us"][name]  # type: ignore[index]
        assert on_time["overruns"] <= before["overruns"] + 0.01 * on_time["steps"], (
            name, before, on_time)


@pytest.mark.realtime
def test_a_late_participants_frames_go_out_when_it_sends_them(
        start_kernel: KernelFactory) -> None:
    """Its frames, asked for each 1 ms, reach the line once per 5 ms step (the periods it
    missed skipped, not sent in a burst), at the wall clock's bus time when they came."""
    report = network(start_kernel, "sleeper")
    frames = report["lines"]["test.line"]["per_sender"]["late"]  # type: ignore[index]
    steps = report["participant_steps_us"]["late"]["steps"]  # type: ignore[index]
    assert abs(frames - steps) <= 2  # one frame per step
    assert frames <= RUN_NS / 5e6 + 5  # about one per 5 ms, not one per 1 ms
