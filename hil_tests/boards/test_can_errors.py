"""Fault confinement on the wire: ACK errors of a lone node, injected bit errors, bus-off and
its recovery after 128 x 11 recessive bits, all at exact bus times (1 Mbit/s: 1 us per bit)."""

from __future__ import annotations

import itertools
from typing import Any

import can

from bench.bus.client.link import Link
from bench.bus.client.participant import Participant
from bench.bus.fault_spec import parse_fault
from bench.bus.faults import ErrorState
from bench.bus.server.launcher import KernelProcess
from firmware_emulators.boards import F28335, Board
from hil_tests.boards import firmware_samples
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread, drain
from hil_tests.reference_wire import reference_frame_bits as frame_bits

ISR_CYCLES = 15_000  # 100 us at 150 MHz: the first ISR (t = 0) releases its frame at 0.1 ms
RELEASE_US = 100
BITS = frame_bits(can.Message(arbitration_id=0x100, is_extended_id=False, data=b"\x01"))


def start_board(kernel_socket: object, boards: list[Board]) -> ParticipantThread:
    def setup(node: Participant) -> None:
        board = Board(F28335, node, {"A": "test.line"}, params={"cycles": str(ISR_CYCLES)})
        firmware_samples.busy_loop(board)
        boards.append(board)

    return ParticipantThread("lonely", kernel_socket, setup)  # type: ignore[arg-type]


def run_with_bit_errors(kernel: KernelProcess, count: int) -> tuple[Any, list[can.Message]]:
    """The board's first ``count`` frames suffer a bit error (injected before it starts); a
    simcan bus acknowledges the rest. Its controller, and what the bus heard, at the end."""
    link = Link("injector", False, kernel.socket_path)
    try:
        assert link.query("inject", line="test.line", can_id=0x100, count=count) == {"ok": True}
    finally:
        link.close()
    boards: list[Board] = []
    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path)) as bus:
        start_board(kernel.socket_path, boards).join()
        kernel.wait(30)
        seen = drain(bus)
    return boards[0].can["A"], seen


def test_a_lone_node_goes_error_passive_and_stays_there(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=1, until_ns=6_000 * US)
    boards: list[Board] = []
    start_board(kernel.socket_path, boards).join()
    kernel.wait(30)
    history = boards[0].can["A"].history
    # Nobody drives the ACK slot (bit BITS - 9): error flag and delimiter follow, 3 bits of
    # intermission, and the retransmission; error-passive adds 8 bits of suspend transmission.
    attempt_active = (BITS - 9 + 1 + 14) + 3
    expected = [(RELEASE_US + k * attempt_active + attempt_active - 3, 8 * (k + 1))
                for k in range(16)]
    assert [(round(t / 1000), tec) for t, _, tec, _ in history[:16]] == expected
    assert [state for _, state, _, _ in history[:16]] == [ErrorState.ACTIVE] * 15 + [
        ErrorState.PASSIVE]
    passive = history[16:]
    assert passive and all(tec == 128 and s is ErrorState.PASSIVE for _, s, tec, _ in passive)
    gaps = {round((b[0] - a[0]) / 1000) for a, b in itertools.pairwise(passive)}
    assert gaps == {attempt_active + 8}
    line = kernel.report()["lines"]["test.line"]
    assert line["frames"] == 0 and line["error_frames"] == len(history)


def test_injected_bit_errors_drive_a_node_bus_off_and_it_recovers(
    start_kernel: KernelFactory,
) -> None:
    kernel = start_kernel(participants=1, until_ns=5_000 * US)
    controller, seen = run_with_bit_errors(kernel, 32)
    on_wire = BITS // 2 + 1 + 14  # the error is seen halfway through the frame
    times, t = [], RELEASE_US
    for k in range(32):
        times.append(t + on_wire)
        t += on_wire + 3 + (8 if k >= 15 else 0)  # passive after the 16th error
    history = controller.history
    assert [round(h[0] / 1000) for h in history[:32]] == times
    assert [h[2] for h in history[:32]] == [8 * (k + 1) for k in range(32)]
    assert history[31][1] is ErrorState.BUS_OFF and history[30][1] is ErrorState.PASSIVE
    # 11 recessive bits close the last error frame, then 127 runs of 11 on the idle line.
    recovered_at = times[31] + 3 + 127 * 11
    assert (round(history[32][0] / 1000), history[32][1], history[32][2]) == (
        recovered_at, ErrorState.ACTIVE, 0)
    errors = [m for m in seen if m.is_error_frame]
    data = [m for m in seen if not m.is_error_frame]
    assert len(errors) == 32  # the acknowledging bus saw each error frame
    # The held frame goes out at once; the next period's frame (ISR at 4 ms) is on time.
    assert [(m.arbitration_id, round(m.timestamp * 1e6)) for m in data] == [
        (0x100, recovered_at + BITS), (0x100, 4000 + RELEASE_US + BITS)]
    assert controller.state is ErrorState.ACTIVE and controller.mailboxes[0].transmitted == 2


def test_each_frame_that_goes_through_counts_its_senders_tec_down(
    start_kernel: KernelFactory,
) -> None:
    """Three bit errors raise the node's TEC to 24; each of its frames that then goes through
    takes one off (ISO 11898-1), so the error at 30 ms finds it at 24 - n + 8."""
    kernel = start_kernel(participants=1, until_ns=40_000 * US,
                          faults=[parse_fault("error-frames:test.line@0.030+0.004,rate=250")])
    controller, seen = run_with_bit_errors(kernel, 3)
    history = controller.history
    assert [h[2] for h in history[:3]] == [8, 16, 24]
    went_through = [m for m in seen if not m.is_error_frame and m.timestamp * 1e9 < history[3][0]]
    assert 5 <= len(went_through) <= 8  # one each 4 ms, from the first period's retransmission
    assert history[3][2] == 24 - len(went_through) + 8
