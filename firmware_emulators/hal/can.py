"""A CAN controller with 32 mailboxes, as the F28335's eCAN and the F28379D's DCAN have: the
Python HAL's face of the board model's CAN module (``firmware_emulators/c_board/src/
model_can.c``, the one C boards run), its mailboxes 0..31 the model's message objects 1..32.

Receive mailboxes accept frames by identifier and mask (a mask bit set means "must match", the
python-can convention). An incoming frame goes to the first matching receive mailbox in the
controller's search order (eCAN: highest-numbered first; DCAN: lowest-numbered first). If that
mailbox still holds a frame firmware has not read, it is overwritten and the loss is counted
(receive overrun), unless the mailbox is overwrite-protected, in which case the search goes on
and the frame is dropped (and counted) when no matching mailbox is free. The union of the
receive mailboxes is installed as the port's filter, so the kernel ships only frames some
mailbox could take.

Transmit mailboxes hand their frame to the line when firmware requests it; the frame leaves at
the end of the ISR that requested it (see :mod:`firmware_emulators.hal.cpu`), and the pending
mailboxes of the node compete by identifier, as the controller's transmit priority does. The
transmit confirmation clears the mailbox. A frame destroyed by an error stays pending: the
kernel's protocol engine retransmits it (:mod:`bench.bus.server.confinement`) and reports the new
error counters, which firmware reads here as ``tec``, ``rec`` and ``state`` (error-active,
error-passive, bus-off), with every change kept in ``history``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from bench.bus import protocol as p
from bench.bus.client.participant import Port
from bench.bus.faults import STATES_BY_CODE, ErrorState
from bench.bus.reports import CanCounters
from bench.contract.e2e import checksum_byte, counter_bits
from bench.errors import ConfigError
from firmware_emulators.hal.cpu import Cpu

MAILBOXES = 32


@dataclass
class RxFrame:
    can_id: int
    data: bytes
    timestamp_ns: int
    extended: bool = False


@dataclass(frozen=True)
class Mailbox:
    """What a mailbox holds now (a view of the model's message object)."""

    number: int
    direction: str  # "rx", "tx" or "off"
    can_id: int
    mask: int
    extended: bool
    overwrite_protect: bool
    frame: RxFrame | None  # rx: received, not yet read (the RMP flag)
    overruns: int  # rx: frames overwritten before firmware read them (RML)
    received: int
    tx_pending: bool  # tx: requested, not yet confirmed (TRS)
    transmitted: int


class CanController:
    """One CAN module of a board (``module`` 0 or 1: its letter A or B)."""

    def __init__(self, label: str, port: Port, cpu: Cpu, module: int = 0) -> None:
        self.label = label
        self.port = port
        self.cpu = cpu
        self.module = module
        self.model = cpu.model
        cpu.ports[module] = port  # (the model's "line" of a Python board: its module)
        self.model.can_attach(module, module)
        port.on_record = self._on_record
        port.set_filters([])

    def _object(self, number: int) -> int:
        if not 0 <= number < MAILBOXES:
            raise ConfigError(f"{self.label} has mailboxes 0..{MAILBOXES - 1}, not {number}")
        return number + 1

    def configure_rx(self, number: int, can_id: int, mask: int | None = None,
                     extended: bool = False, overwrite_protect: bool = False) -> None:
        full = 0x1FFFFFFF if extended else 0x7FF
        self.model.can_setup(self.module, self._object(number), False, can_id, extended,
                             full if mask is None else mask & full, overwrite_protect)

    def configure_tx(self, number: int, can_id: int, extended: bool = False) -> None:
        self.model.can_setup(self.module, self._object(number), True, can_id, extended, 0,
                             False)

    def transmit(self, number: int, data: bytes) -> bool:
        """Request transmission from mailbox ``number``; False if it is still busy."""
        sent = self.model.can_request(self.module, self._object(number), bytes(data),
                                      self.cpu.node.now)
        if sent < 0:
            raise ConfigError(f"{self.label} mailbox {number} is not a transmit mailbox")
        return bool(sent)

    def abort(self, number: int) -> None:
        """Reset mailbox ``number``'s transmit request (the eCAN's TRR, the DCAN's TxRqst):
        its frame is taken back unless it is already on the wire; the mailbox is free again
        when the controller confirms either (``aborted`` counts the frames taken back)."""
        self.model.can_abort(self.module, self._object(number), self.cpu.node.now)

    def read(self, number: int) -> RxFrame | None:
        """Take the frame waiting in receive mailbox ``number`` (None if there is none)."""
        taken = self.model.can_take(self.module, self._object(number))
        return None if taken is None else RxFrame(*taken)

    def _on_record(self, record: p.Record) -> None:
        _, time_ns, can_id, flags, dlc, data = record
        if self.model.can_record(self.module, time_ns, can_id, flags, dlc, data,
                                 self.cpu.node.now):
            self.cpu.arm()  # (it raised an interrupt the CPU was too busy for)

    @property
    def mailboxes(self) -> list[Mailbox]:
        boxes = []
        for number in range(MAILBOXES):
            (direction, can_id, mask, extended, protect, unread, overruns, received, pending,
             transmitted) = self.model.can_object(self.module, number + 1)
            peek = self.model.can_take(self.module, number + 1, False) if unread else None
            boxes.append(Mailbox(number, direction, can_id, mask, extended, protect,
                                 None if peek is None else RxFrame(*peek), overruns, received,
                                 pending, transmitted))
        return boxes

    def _counter(self, key: str) -> int:
        return int(self.model.can_module(self.module)[key])

    tec = property(lambda self: self._counter("tec"))
    rec = property(lambda self: self._counter("rec"))
    dropped = property(lambda self: self._counter("rx_dropped"))
    suppressed = property(lambda self: self._counter("suppressed"))
    aborted = property(lambda self: self._counter("aborted"))

    @property
    def state(self) -> ErrorState:
        return STATES_BY_CODE[self._counter("state")]

    @property
    def history(self) -> list[tuple[int, ErrorState, int, int]]:
        """Every change of the error counters: (bus time, state, TEC, REC)."""
        return [(t, STATES_BY_CODE[state], tec, rec)
                for t, state, tec, rec in self.model.can_history(self.module)]

    # faults (firmware_emulators.boards.faults) and the firmware's own count of busy mailboxes
    @property
    def busy(self) -> int:
        """Transmit requests firmware found its mailbox still pending for."""
        return self._counter("busy")

    @busy.setter
    def busy(self, value: int) -> None:
        self.model.can_set(self.module, "busy", value)

    def protect(self, message: Any) -> None:
        """``message`` (a cantools message this controller sends) carries E2E protection: the
        board model's E2E faults rewrite its frames (model_e2e.c)."""
        index = checksum_byte(message)
        self.model.protect(self.module, message.frame_id, -1 if index is None else index,
                           counter_bits(message))

    def report(self) -> CanCounters:
        counters = self.model.can_module(self.module)
        return {
            "state": self.state.value, "tec": counters["tec"], "rec": counters["rec"],
            "rx_overruns": counters["rx_overruns"], "rx_dropped": counters["rx_dropped"],
            "transmitted": counters["transmitted"], "received": counters["received"],
            **({"suppressed": counters["suppressed"]} if counters["suppressed"] else {}),
            **({"busy": counters["busy"]} if counters["busy"] else {}),
            **({"aborted": counters["aborted"]} if counters["aborted"] else {}),
        }
