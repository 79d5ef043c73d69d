"""Boards on the simulated network: execution time, peripheral sets, crashes, determinism."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import can
import pytest

from bench.bus.client.participant import Participant
from bench.procs import Child, ChildGroup
from firmware_emulators.boards import F28335, F28379D, Board, PeripheralError
from hil_tests.boards import firmware_samples
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread, drain

SAMPLES = "hil_tests.boards.firmware_samples"


def run_busy_board(start_kernel: KernelFactory, cycles: int) -> tuple[Board, list[can.Message]]:
    kernel = start_kernel(participants=1, until_ns=100_000 * US)
    boards: list[Board] = []

    def setup(node: Participant) -> None:
        board = Board(F28335, node, {"A": "test.line"}, params={"cycles": str(cycles)})
        firmware_samples.busy_loop(board)
        boards.append(board)

    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path)) as bus:
        ParticipantThread("f28335", kernel.socket_path, setup).join()
        kernel.wait(30)
        return boards[0], drain(bus)


def test_a_2_ms_isr_at_250_hz_loads_the_cpu_50_percent(start_kernel: KernelFactory) -> None:
    board, frames = run_busy_board(start_kernel, 300_000)  # 300,000 / 150 MHz = 2 ms
    isr = board.cpu.timers[0]
    assert board.cpu.load == pytest.approx(0.5, abs=0.01)
    assert (isr.runs, isr.overruns, isr.lost) == (26, 0, 0)  # 0, 4, ..., 100 ms
    # Each frame leaves when its ISR ends: trigger (k * 4 ms) + 2 ms, on an idle line.
    starts = [round(m.timestamp * 1e9) - 1000 * 55 for m in frames]  # 0x100 + 1 byte: 55 bits
    assert starts[:3] == [2_000_000, 6_000_000, 10_000_000]


def test_a_4_67_ms_isr_at_250_hz_overruns_and_is_reported(start_kernel: KernelFactory) -> None:
    board, frames = run_busy_board(start_kernel, 700_000)  # 4.667 ms in a 4 ms period
    isr = board.cpu.timers[0]
    assert isr.overruns == isr.runs > 0
    assert isr.lost > 0  # triggers that found the previous one still pending
    assert board.cpu.load == pytest.approx(1.0, abs=0.01)
    assert board.report()["cpu"]["isrs"]["loop"]["overruns"] == isr.overruns
    # An ISR that starts late finds the previous frame still on the wire and its mailbox busy,
    # as firmware on the real board would: only confirmed transmissions reach the bus.
    assert len(frames) == board.can["A"].mailboxes[0].transmitted < isr.runs


def test_the_peripheral_set_is_enforced(start_kernel: KernelFactory) -> None:
    kernel = start_kernel()
    with Participant("probe", kernel.socket_path) as node:
        with pytest.raises(PeripheralError, match="TMS320F28335 has eCAN A, B; there is no eCAN-C"):
            Board(F28335, node, {"C": "test.line"})
        board = Board(F28379D, node, {})
        with pytest.raises(PeripheralError, match="24 ADC channels"):
            F28379D.adc_channel(24)
        with pytest.raises(PeripheralError, match="no SPI-D"):
            board.spi("D")
        with pytest.raises(PeripheralError, match="not attached to a line"):
            board.can_module("A")
        assert F28335.adc_channel(15) == 15
        with pytest.raises(PeripheralError, match="16 ADC channels"):
            F28335.adc_channel(16)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--board", "f28335", "--firmware", "sampler", "--can", "C=x"], "no eCAN-C"),
        (["--board", "f2837", "--firmware", "sampler"], "unknown board 'f2837'"),
        (["--board", "f28335", "--firmware", "pid"], "unknown firmware 'pid'; available:"),
        (["--board", "f28335", "--firmware", "sampler", "--can", "A"], "write KEY=VALUE"),
    ],
)
def test_emulate_mistakes_give_one_line(start_kernel: KernelFactory, args: list[str],
                                        needle: str) -> None:
    kernel = start_kernel()
    done = subprocess.run(
        [sys.executable, "-m", "bench", "emulate", *args, "--socket", str(kernel.socket_path)],
        capture_output=True, text=True, timeout=60,
    )
    assert done.returncode == 2, done.stderr
    assert needle in done.stderr and "Traceback" not in done.stderr


def board(name: str, firmware: str, sock: Path, node_id: int, seed: int = 0) -> Child:
    return Child.python(name, ["-m", "bench", "emulate", "--board", "f28335", "--firmware",
                               firmware, "--can", "A=test.line", "--node-id", str(node_id),
                               "--name", name, "--seed", str(seed), "--socket", str(sock)])


def test_a_crashing_firmware_is_reported_and_the_network_goes_on(
    start_kernel: KernelFactory,
) -> None:
    kernel = start_kernel(participants=2, until_ns=100_000 * US)
    with ChildGroup() as group, can.Bus(interface="simcan", channel="test.line",
                                        socket=str(kernel.socket_path)) as bus:
        bad = group.add(board("bad", f"{SAMPLES}:crash_after", kernel.socket_path, 1))
        good = group.add(board("good", "sampler", kernel.socket_path, 2))
        assert bad.wait(60) == 3
        kernel.wait(60)
        assert good.wait(30) == 0
        frames = drain(bus)
    assert "raised at bus time 0.036000 s" in bad.output
    assert "RuntimeError: firmware bug" in bad.output and "Traceback" in bad.output
    assert [d["name"] for d in kernel.report()["departures"]] == ["bad"]
    late = {m.arbitration_id for m in frames if m.timestamp > 0.05}
    assert late == {0x182}  # the good board's frames go on to the end


def test_timer_triggered_adc_and_gpio_act_at_their_hardware_times(
    start_kernel: KernelFactory,
) -> None:
    kernel = start_kernel(participants=1, until_ns=20_000 * US)
    seen: list[tuple[int, int, bool]] = []
    boards: list[Board] = []

    def setup(node: Participant) -> None:
        board = Board(F28335, node, {})
        board.adc.connect(2, lambda t: t / 1e9 * 100)  # 0.1 V per millisecond
        board.inputs.set("shoe.contact", 1.0)
        board.gpio.connect(17, "shoe.contact")
        board.gpio.connect(40, "motor.enable")

        def isr() -> None:  # 3 ms of work every 4 ms, behind a 1 ms ISR that runs first
            seen.append((node.now, board.adc.results[2], board.gpio.read(17)))
            board.gpio.write(40, True)

        board.timer("busy", 4_000_000, lambda: None, 150_000, first_ns=0)  # 1 ms
        control = board.timer("control", 4_000_000, isr, 450_000, first_ns=0)  # 3 ms
        board.adc.trigger_on(control)
        boards.append(board)

    ParticipantThread("board", kernel.socket_path, setup).join()
    # The ADC converts at the timer event (t = 4k ms), the ISR body runs when the CPU is free.
    assert seen[:2] == [(1_000_000, 0, True), (5_000_000, round(0.4 / 3.0 * 4095), True)]
    writes = list(boards[0].outputs.history)[:2]  # at the end of each ISR
    assert writes == [(4_000_000, "motor.enable", 1.0), (8_000_000, "motor.enable", 1.0)]
    assert boards[0].cpu.load == pytest.approx(1.0, abs=0.01)
    assert [isr.overruns for isr in boards[0].cpu.timers] == [0, 0]  # just fits


def test_a_parameter_comes_as_its_defaults_type_and_a_bad_one_is_one_error() -> None:
    from bench.errors import ConfigError
    from firmware_emulators.boards.board import Board
    from firmware_emulators.boards.spec import BOARDS

    class Quiet:  # what a Board needs of its node, for a board that never runs
        name, now = "Probe", 0

    params = {"ms": "2.5", "n": "0x600", "on": "yes", "bad": "ten", "nan": "nan"}
    board = Board(BOARDS["f28335"], Quiet(), {}, params=params)  # type: ignore[arg-type]
    assert board.param("ms", 10.0) == 2.5 and board.param("n", 12) == 0x600
    assert board.param("on", False) is True and board.param("absent", 7) == 7
    assert board.param("ms", "x") == "2.5"
    with pytest.raises(ConfigError, match=r"board Probe: param bad = 'ten': give a whole number"):
        board.param("bad", 1)
    with pytest.raises(ConfigError, match="give a number"):
        board.param("nan", 1.0)


def test_a_firmware_traceback_leaves_out_the_benchs_frames_and_keeps_the_firmwares() -> None:
    """Which frames are the bench's (left out before the firmware's first): bench/ and
    firmware_emulators/ (boards, HAL, processes), but not the seed firmware in
    firmware_emulators/firmware/, nor a user's."""
    import traceback
    from pathlib import Path

    import bench
    from firmware_emulators.processes import board_jobs

    root = Path(bench.__file__).resolve().parents[1]

    def frame(path: Path) -> traceback.FrameSummary:
        return traceback.FrameSummary(str(path), 1, "f")

    assert board_jobs._the_benchs(frame(root / "bench" / "bus" / "client" / "participant.py"))
    assert board_jobs._the_benchs(frame(root / "firmware_emulators" / "boards" / "board.py"))
    assert board_jobs._the_benchs(frame(root / "firmware_emulators" / "processes" / "packed.py"))
    assert not board_jobs._the_benchs(frame(
        root / "firmware_emulators" / "firmware" / "palexo" / "master.py"))
    assert not board_jobs._the_benchs(frame(Path("/home/user/project/firmware.py")))
