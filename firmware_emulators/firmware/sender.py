"""What every node of the bench's networks does the same way: send one DBC message from one
mailbox with its AliveCounter and checksum, and a 100 ms NMT-style heartbeat."""

from __future__ import annotations

from typing import Any

from bench.contract.e2e import protect
from firmware_emulators.boards.board import Board

HEARTBEAT_NS = 100_000_000
OPERATIONAL = 2
HEARTBEAT_ISR_CYCLES = 2_000  # the heartbeat ISR, C nodes' too


class Sender:
    """One DBC message (``spec``, a cantools message) from one mailbox."""

    def __init__(self, board: Board, spec: Any, mailbox: int, module: str = "A") -> None:
        self.spec = spec
        self.can = board.can_module(module)
        self.mailbox = mailbox
        self.counter = 0
        self.can.configure_tx(mailbox, self.spec.frame_id)
        self.can.protect(spec)  # (the E2E faults act on its frames: boards/faults.py)

    def send(self, signals: dict[str, float]) -> None:
        if self.can.transmit(self.mailbox, protect(self.spec, signals, self.counter)):
            self.counter += 1  # one count per frame handed over (a busy mailbox sends none)

    def abort(self) -> None:
        """Take back the frame still waiting in the mailbox (not one already on the wire)."""
        self.can.abort(self.mailbox)


def heartbeat(board: Board, spec: Any, module: str = "A", mailbox: int = 1) -> None:
    """The heartbeat every node sends: operational, every 100 ms from 100 ms on."""
    sender = Sender(board, spec, mailbox, module)
    board.timer("heartbeat", HEARTBEAT_NS, lambda: sender.send({"NodeState": OPERATIONAL}),
                HEARTBEAT_ISR_CYCLES, first_ns=HEARTBEAT_NS)
