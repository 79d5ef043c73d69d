"""A CAN controller with 32 mailboxes, as the F28335's eCAN and the F28379D's DCAN have.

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

from collections import deque
from dataclasses import dataclass, field

from bench.bus import protocol as p
from bench.bus.client.participant import Port
from bench.bus.faults import STATES_BY_CODE, ErrorState
from bench.bus.reports import CanCounters
from bench.errors import ConfigError
from firmware_emulators.hal.cpu import Cpu

MAILBOXES = 32


@dataclass
class RxFrame:
    can_id: int
    data: bytes
    timestamp_ns: int
    extended: bool = False


@dataclass
class Mailbox:
    number: int
    direction: str = "off"  # "rx", "tx" or "off"
    can_id: int = 0
    mask: int = 0x7FF
    extended: bool = False
    overwrite_protect: bool = False
    frame: RxFrame | None = None  # rx: received, not yet read (the RMP flag)
    overruns: int = 0  # rx: frames overwritten before firmware read them (RML)
    received: int = 0
    tx_pending: bool = False  # tx: requested, not yet confirmed (TRS)
    transmitted: int = 0
    queue: deque[int] = field(default_factory=deque)

    def matches(self, can_id: int, extended: bool) -> bool:
        return extended == self.extended and (can_id ^ self.can_id) & self.mask == 0


class CanController:
    """One CAN module of a board (``module`` is its letter: eCAN-A, DCAN-B, ...)."""

    def __init__(self, label: str, search_high_first: bool, port: Port, cpu: Cpu) -> None:
        self.label = label
        self.port = port
        self.cpu = cpu
        self.tec = 0
        self.rec = 0
        self.state = ErrorState.ACTIVE
        self.history: list[tuple[int, ErrorState, int, int]] = []  # (bus time, state, TEC, REC)
        self.mailboxes = [Mailbox(n) for n in range(MAILBOXES)]
        self._order = list(reversed(self.mailboxes)) if search_high_first else self.mailboxes
        self.dropped = 0  # frames no free mailbox could take (all overwrite-protected and full)
        # faults (firmware_emulators.boards.faults): requests that go nowhere, or leave late
        self.silenced = False
        self.suppressed = 0
        self.delay_ns = 0
        self.busy = 0  # transmit requests firmware found its mailbox still pending for
        self.aborted = 0  # frames taken back by a transmit request reset (abort)
        self._awaiting_confirmation: deque[Mailbox] = deque()
        port.on_record = self._on_record
        port.set_filters([])

    def _mailbox(self, number: int) -> Mailbox:
        if not 0 <= number < MAILBOXES:
            raise ConfigError(f"{self.label} has mailboxes 0..{MAILBOXES - 1}, not {number}")
        return self.mailboxes[number]

    def configure_rx(self, number: int, can_id: int, mask: int | None = None,
                     extended: bool = False, overwrite_protect: bool = False) -> None:
        full = 0x1FFFFFFF if extended else 0x7FF
        box = self._mailbox(number)
        box.direction, box.can_id, box.extended = "rx", can_id, extended
        box.mask = full if mask is None else mask & full
        box.overwrite_protect = overwrite_protect
        self._install_filters()

    def configure_tx(self, number: int, can_id: int, extended: bool = False) -> None:
        box = self._mailbox(number)
        box.direction, box.can_id, box.extended = "tx", can_id, extended

    def _install_filters(self) -> None:
        self.port.set_filters([
            {"can_id": box.can_id, "can_mask": box.mask, "extended": box.extended}
            for box in self.mailboxes if box.direction == "rx"
        ])

    def transmit(self, number: int, data: bytes) -> bool:
        """Request transmission from mailbox ``number``; False if it is still busy."""
        box = self._mailbox(number)
        if box.direction != "tx":
            raise ConfigError(f"{self.label} mailbox {number} is not a transmit mailbox")
        if box.tx_pending or self.state is ErrorState.BUS_OFF:
            return False
        if self.silenced:
            self.suppressed += 1
            return True
        box.tx_pending = True
        payload = bytes(data)
        self._awaiting_confirmation.append(box)
        delay = self.delay_ns
        self.cpu.emit(
            lambda t: self.port.send_frame(box.can_id, payload, box.extended, at_ns=t + delay)
        )
        return True

    def abort(self, number: int) -> None:
        """Reset mailbox ``number``'s transmit request (the eCAN's TRR, the DCAN's TxRqst):
        its frame is taken back unless it is already on the wire; the mailbox is free again
        when the controller confirms either (``aborted`` counts the frames taken back)."""
        box = self._mailbox(number)
        if box.tx_pending:
            self.cpu.emit(lambda t: self.port.abort_frames(box.can_id, box.extended, at_ns=t))

    def read(self, number: int) -> RxFrame | None:
        """Take the frame waiting in receive mailbox ``number`` (None if there is none)."""
        box = self._mailbox(number)
        frame, box.frame = box.frame, None
        return frame

    def _on_record(self, record: p.Record) -> None:
        _, time_ns, can_id, flags, dlc, data = record
        extended = bool(flags & p.FLAG_EXTENDED)
        if flags & p.FLAG_ERROR:
            self._error(time_ns, data)
            return
        if flags & p.FLAG_OWN:
            for box in self._awaiting_confirmation:
                if box.can_id == can_id and box.extended == extended:
                    self._awaiting_confirmation.remove(box)
                    box.tx_pending = False
                    if flags & p.FLAG_ABORT:
                        self.aborted += 1
                        return
                    box.transmitted += 1
                    break
            self.tec = max(0, self.tec - 1)
            return
        self.rec = 127 if self.rec > 127 else max(0, self.rec - 1)
        frame = RxFrame(can_id, bytes(data[:dlc]), time_ns, extended)
        for box in self._order:
            if box.direction != "rx" or not box.matches(can_id, extended):
                continue
            if box.frame is not None:
                if box.overwrite_protect:
                    continue  # look for the next matching mailbox
                box.overruns += 1  # the unread frame is lost
            box.frame = frame
            box.received += 1
            return
        self.dropped += 1

    def _error(self, time_ns: int, info: bytes) -> None:
        """An error record from the kernel: the counters as its protocol engine has them."""
        tec, rec, state, _kind = p.ERROR_INFO.unpack(info)
        self.tec, self.rec, self.state = tec, rec, STATES_BY_CODE[state]
        self.history.append((time_ns, self.state, tec, rec))

    def report(self) -> CanCounters:
        return {
            "state": self.state.value, "tec": self.tec, "rec": self.rec,
            "rx_overruns": sum(b.overruns for b in self.mailboxes), "rx_dropped": self.dropped,
            "transmitted": sum(b.transmitted for b in self.mailboxes),
            "received": sum(b.received for b in self.mailboxes),
            **({"suppressed": self.suppressed} if self.suppressed else {}),
            **({"busy": self.busy} if self.busy else {}),
            **({"aborted": self.aborted} if self.aborted else {}),
        }
