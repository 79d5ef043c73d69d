"""A board on a real python-can bus in real time (statistical timing bounds only)."""

from __future__ import annotations

import itertools
import os
import statistics
import subprocess
import sys
from collections.abc import Callable

import can
import pytest

from bench.bus import protocol as p
from firmware_emulators.boards import F28335, Board
from firmware_emulators.firmware.sampler import setup as sampler
from firmware_emulators.processes.realtime import WallClockNode, run_nodes
from firmware_emulators.processes.realtime_bus import SharedBuses
from hil_tests.helpers import heard_on


def run_board_on(channel_spec: str, observer: can.BusABC, seconds: float) -> list[can.Message]:
    node = WallClockNode("rt-board")
    board = Board(F28335, node, {"A": channel_spec}, params={"node_id": "1"})
    sampler(board)
    with heard_on(observer) as frames:
        try:
            node.run(seconds)
        finally:
            node.close()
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
    monkeypatch.setattr("firmware_emulators.processes.realtime.time.sleep",
                        lambda s: wall.__setitem__(0, wall[0] + round(s * 1e9)))
    fired: list[tuple[str, int]] = []
    node.call_every(4_000_000, lambda: fired.append(("period", node.now)))
    node.call_at(40_000_000, lambda: fired.append(("at the end", node.now)))
    node.call_at(39_000_000, lambda: fired.append(("before the end", node.now)))
    node.run(0.040)
    assert [t for what, t in fired if what == "period"] == [4_000_000 * k for k in range(1, 10)]
    assert ("before the end", 39_000_000) in fired
    assert wall[0] == 40_000_000 and all(what != "at the end" for what, _ in fired)


def scripted_wall(monkeypatch: pytest.MonkeyPatch, node: WallClockNode) -> list[int]:
    """A wall clock whose every sleep ends exactly on its deadline (deterministic)."""
    wall = [0]
    monkeypatch.setattr(node, "_wall_ns", lambda: wall[0])
    monkeypatch.setattr("firmware_emulators.processes.realtime.time.sleep",
                        lambda s: wall.__setitem__(0, wall[0] + round(s * 1e9)))
    return wall


def test_boards_of_one_process_share_a_bus_and_hear_each_other() -> None:
    # one python-can bus for both boards' ports; what one sends reaches the other as the wire
    # would carry it (a socket does not hear itself), and the outside once; what the outside
    # sends reaches both, each through its own filters
    buses = SharedBuses()
    a, b = WallClockNode("a", buses=buses), WallClockNode("b", buses=buses)
    heard: dict[str, list[tuple[int, int]]] = {"a": [], "b": []}
    try:
        with can.Bus(interface="virtual", channel="hil-shared") as outside:
            ports = {node.name: node.port("virtual:hil-shared") for node in (a, b)}
            for name, port in ports.items():
                port.on_record = lambda r, name=name: heard[name].append((r[2], r[3]))
            assert len(buses.channels) == 1 and ports["a"].bus is ports["b"].bus
            ports["a"].send_frame(0x101, b"\x01")
            ports["a"].flush_due(0)
            assert heard == {"a": [(0x101, p.FLAG_OWN)], "b": [(0x101, 0)]}
            received = outside.recv(1.0)
            assert received is not None and received.arbitration_id == 0x101
            assert outside.recv(0.05) is None  # sent once, for the process
            ports["b"].set_filters([{"can_id": 0x300, "can_mask": 0x7FF}])
            outside.send(can.Message(arbitration_id=0x200, is_extended_id=False, data=b"\x02"))
            outside.send(can.Message(arbitration_id=0x300, is_extended_id=False, data=b"\x03"))
            time_limit = 100
            while len(heard["a"]) < 3 and time_limit:
                buses.poll(0)
                time_limit -= 1
            assert heard["a"][1:] == [(0x200, 0), (0x300, 0)]
            assert heard["b"][1:] == [(0x300, 0)]  # 0x200 filtered out by b alone
    finally:
        a.close()
        b.close()


def test_boards_of_one_process_fire_in_time_order_and_a_failing_one_leaves_alone(
        monkeypatch: pytest.MonkeyPatch) -> None:
    a, b = WallClockNode("a"), WallClockNode("b")
    scripted_wall(monkeypatch, a)
    fired: list[tuple[str, int]] = []

    def b_tick() -> None:
        fired.append(("b", b.now))
        if b.now == 10_000_000:
            raise RuntimeError("firmware bug")

    a.call_every(4_000_000, lambda: fired.append(("a", a.now)))
    b.call_every(4_000_000, b_tick, first_ns=2_000_000)
    b.call_at(8_000_000, lambda: fired.append(("b at 8", b.now)))
    left: list[str] = []
    run_nodes([a, b], 0.020, failed=lambda node: left.append(node.name))
    assert fired == [("b", 2_000_000), ("a", 4_000_000), ("b", 6_000_000), ("a", 8_000_000),
                     ("b at 8", 8_000_000), ("b", 10_000_000), ("a", 12_000_000),
                     ("a", 16_000_000)]  # b left at 10 ms: not at 14 or 18
    assert left == ["b"] and b.ports == []
    c = WallClockNode("c")
    scripted_wall(monkeypatch, c)

    def bug() -> None:
        raise RuntimeError("firmware bug")

    c.call_at(1_000_000, bug)
    with pytest.raises(RuntimeError, match="firmware bug"):  # no ``failed``: the run ends
        c.run(0.005)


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
        [sys.executable, "-m", "bench", "emulate", "--board", "f28335", "--firmware",
         "sampler", "--can", "A=virtual:lonely", "--duration", "0.2"],
        capture_output=True, text=True, timeout=60,
    )
    assert done.returncode == 0 and "runs in real time on virtual:lonely" in done.stdout
    bad = subprocess.run(
        [sys.executable, "-m", "bench", "emulate", "--board", "f28335", "--firmware",
         "sampler", "--can", "A=nosuchinterface:x", "--duration", "0.2"],
        capture_output=True, text=True, timeout=60,
    )
    assert bad.returncode == 2 and "cannot open python-can bus" in bad.stderr
    assert "Traceback" not in bad.stderr


class HandNode:
    """A board's clock moved by hand: what a wall-clock host does, stall included."""

    name = "by-hand"

    def __init__(self) -> None:
        self.now = 0
        self.later: list[tuple[int, Callable[[], None]]] = []

    def call_at(self, when_ns: int, callback: Callable[[], None]) -> None:
        self.later.append((when_ns, callback))

    def due(self) -> tuple[int, Callable[[], None]]:
        """The one wake the board asked for (and it is taken)."""
        [wake] = self.later
        self.later.clear()
        return wake


@pytest.mark.parametrize("host_runs_it_at", [500_000, 2_400_000])
def test_an_isr_the_host_runs_late_still_starts_when_the_cpu_became_free(
        host_runs_it_at: int) -> None:
    # a 500 us ISR takes the CPU at 0; the 2 ms control ISR, triggered then, waits for it.
    # In virtual time it runs at 0.5 ms; on the wall clock a stalled host may run it only at
    # 2.4 ms. Either way the model's ISR starts at 0.5 ms, ends at 0.6 ms, its output leaves
    # then, and it has not overrun its period (the host's lateness is judged elsewhere). At
    # 2.4 ms its second trigger, 2 ms, is due too: it runs then, at the late wake
    from firmware_emulators.hal.cpu import Cpu

    node = HandNode()
    cpu = Cpu(node, 100_000_000)  # type: ignore[arg-type]
    left: list[int] = []
    long = cpu.timer("long", 10_000_000, lambda: None, 50_000)  # 500 us
    control = cpu.timer("control", 2_000_000, lambda: cpu.emit(left.append), 10_000)  # 100 us
    when, wake = node.due()
    assert when == 0
    wake()  # both at 0: timer 0 ("long") first
    when, deferred = node.due()
    assert when == 500_000 and control.runs == 0 and long.runs == 1
    node.now = host_runs_it_at
    deferred()
    late = host_runs_it_at >= 2_000_000
    assert (control.runs, control.overruns, long.overruns) == (1 + late, 0, 0)
    assert left == [600_000, 2_500_000][:1 + late]
    assert cpu.busy_until == [600_000, 2_500_000][late]
    assert cpu.busy_ns == 600_000 + 100_000 * late


def test_a_transmit_request_reset_on_a_python_can_bus_takes_back_what_has_not_left() -> None:
    """The master's sender aborts a command that waited too long; on a python-can bus the board
    takes back its frames of that ID not yet handed to the bus, each confirmed as aborted."""
    from bench.bus import protocol as p
    from firmware_emulators.processes.realtime_bus import BusPort

    node = HandNode()
    port = BusPort(node, "virtual:x", None)  # type: ignore[arg-type]
    seen: list[p.Record] = []
    port.on_record = seen.append
    port.send_frame(0x100, b"\x01", at_ns=10)
    port.send_frame(0x200, b"\x02", at_ns=10)
    port.send_frame(0x100, b"\x03", at_ns=20)
    port.abort_frames(0x100, at_ns=5)
    assert [(f[2], f[3]) for f in port.pending] == [(0x200, b"\x02")]
    assert [(r[1], r[2], r[3], r[5][:1]) for r in seen] == [
        (5, 0x100, p.FLAG_OWN | p.FLAG_ABORT, b"\x01"), (5, 0x100, p.FLAG_OWN | p.FLAG_ABORT,
                                                         b"\x03")]
