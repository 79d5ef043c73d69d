"""Firmware used by the board tests (loaded as ``hil_tests.boards.firmware_samples:NAME``)."""

from __future__ import annotations

from firmware_emulators.boards.board import Board


def busy_loop(board: Board) -> None:
    """One 250 Hz ISR of ``cycles`` cycles that sends one frame from mailbox 0."""
    cycles = int(board.param("cycles", "300000"))
    can = board.can_module("A")
    can.configure_tx(0, 0x100)
    board.timer("loop", 4_000_000, lambda: can.transmit(0, b"\x01"), cycles)


def crash_after(board: Board) -> None:
    """Sends at 250 Hz, then raises in its ISR at the 10th period."""
    can = board.can_module("A")
    can.configure_tx(0, 0x120)
    runs = [0]

    def isr() -> None:
        runs[0] += 1
        if runs[0] == 10:
            raise RuntimeError("firmware bug: index out of range in the control table")
        can.transmit(0, bytes([runs[0]]))

    board.timer("loop", 4_000_000, isr, 10_000)
