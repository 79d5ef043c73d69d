"""Faults inside a board, each exactly over its window of bus time: its protected frames'
checksum, alive counter and values, its SPI encoders, its ADC inputs."""

from __future__ import annotations

import can

from bench.bus.client.participant import Participant
from bench.bus.fault_spec import parse_fault
from bench.contract.e2e import valid_checksum
from firmware_emulators.boards import F28335, Board
from firmware_emulators.boards.faults import schedule_faults
from firmware_emulators.firmware import sampler
from firmware_emulators.firmware.palexo.network import message
from firmware_emulators.firmware.sender import Sender
from firmware_emulators.hal.adc import Adc
from firmware_emulators.hal.noise import BoardRandom
from firmware_emulators.hal.pins import Inputs
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread, drain

ANGLE = message("palexo.left", "Angle_AngleL1")
CYCLE_NS = 4_000 * US


def run_board(start_kernel: KernelFactory, setup: object, faults: list[str],
              until_ns: int = 60_000 * US) -> list[can.Message]:
    kernel = start_kernel(participants=1, until_ns=until_ns)
    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path)) as bus:
        def build(node: Participant) -> None:
            board = Board(F28335, node, {"A": "test.line"}, seed=1)
            setup(board)  # type: ignore[operator]
            schedule_faults(board, [parse_fault(text) for text in faults])

        ParticipantThread("AngleL1", kernel.socket_path, build).join()
        kernel.wait(30)
        return [m for m in drain(bus) if not m.is_error_frame]


def angle_sender(board: Board) -> None:
    """An angle each cycle from 1 deg up by 1 deg, protected (alive counter, CRC)."""
    sender = Sender(board, ANGLE, 0)
    angle = [0.0]

    def isr() -> None:
        angle[0] += 1.0
        sender.send({"Angle": angle[0], "Status": 0})

    board.timer("send", CYCLE_NS, isr, 1_000, first_ns=CYCLE_NS)


def decoded(frames: list[can.Message]) -> list[tuple[int, bool, int, float]]:
    """(cycle, checksum valid, alive counter, angle) of each frame."""
    out = []
    for m in frames:
        signals = ANGLE.decode(m.data, decode_choices=False)
        out.append((round(m.timestamp * 1e9) // CYCLE_NS, valid_checksum(ANGLE, m.data),
                    int(signals["AliveCounter"]), float(signals["Angle"])))
    return out


def test_protected_frames_go_bad_exactly_while_the_faults_last(
    start_kernel: KernelFactory,
) -> None:
    frames = decoded(run_board(start_kernel, angle_sender, [
        "bad-crc:AngleL1@0.012+0.008", "bad-counter:AngleL1@0.028+0.012",
        "stale:AngleL1@0.044+0.008"]))
    by_cycle = {cycle: rest for cycle, *rest in frames}
    assert [c for c, (ok, _, _) in by_cycle.items() if not ok] == [3, 4]  # 12..20 ms
    counters = [by_cycle[c][1] for c in range(6, 12)]
    assert counters == [5, 6, 6, 6, 6, 7]  # frozen from 28 ms, on again at 40 ms (step 0)
    angles = [by_cycle[c][2] for c in range(10, 14)]
    assert angles == [10.0, 11.0, 11.0, 13.0]  # 44..52 ms repeat the value of 44 ms
    assert all(by_cycle[c][0] for c in range(10, 14))  # stale frames pass E2E: unseen


def test_an_encoder_fault_is_seen_by_its_reader_only_while_it_lasts(
    start_kernel: KernelFactory,
) -> None:
    frames = run_board(start_kernel, sampler.setup, ["encoder:AngleL1@0.012+0.008,mode=parity"],
                       until_ns=30_000 * US)
    status = {round(m.timestamp * 1e9) // sampler.PERIOD_NS: m.data[4] for m in frames}
    assert [c for c, s in status.items() if s & 1] == [3, 4]  # parity fails 12..20 ms


def test_adc_inputs_open_short_stick_and_drift() -> None:
    adc = Adc("F28335", 4, Inputs(), BoardRandom("1"))
    for channel in range(4):
        adc.connect(channel, lambda t: 1.0 + t / 1e9)  # 1 V, rising 1 V/s
    adc.sample(0)
    for channel, mode in enumerate(("open", "short", "stuck", "drift")):
        adc.set_fault(channel, mode, 0.6)
    codes = [list(adc.sample(ns)) for ns in (0, 1_000_000_000)]
    # round(V / 3.0 V x 4095): 1.0 V is 1365, 2.0 V 2730, 2.6 V 3549; the reference 4095
    assert codes[0] == [4095, 0, 1365, 1365]
    assert codes[1] == [4095, 0, 1365, 3549]  # stuck holds 1 V; drift adds 0.6 V/s to 2 V
    adc.set_fault(3, None)
    assert adc.sample(1_000_000_000)[3] == 2730
