"""``bus-load``: a node that loads its line, for soak runs and timing under load.

Every ``period_us`` (default 4000) its timer ISR requests ``frames`` (default 12) 8-byte
frames from as many transmit mailboxes, IDs ``base_id`` (default 0x600) upwards: low
priority, so that the network's own traffic wins arbitration and meets only their blocking.
A mailbox whose frame has not left by its next request is counted as ``busy`` in the board's
report (the line could not carry the load asked), never queued twice.
"""

from __future__ import annotations

from firmware_emulators.boards.board import Board
from firmware_emulators.hal.cpu import Cost

ISR_CYCLES: Cost = 2_000


def setup(board: Board) -> None:
    frames = board.param("frames", 12)
    base_id = board.param("base_id", 0x600)
    period_ns = int(board.param("period_us", 4000.0) * 1000)
    can = board.can_module("A")
    for k in range(frames):
        can.configure_tx(k, base_id + k)
    counter = [0]

    def isr() -> None:
        counter[0] += 1
        payload = counter[0].to_bytes(4, "little") * 2
        for k in range(frames):
            if not can.transmit(k, payload):
                can.busy += 1

    board.timer("load", period_ns, isr, ISR_CYCLES, first_ns=period_ns // 2)
