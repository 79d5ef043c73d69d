"""Errors on the wire and fault confinement, as the CAN protocol engine of each node does it.

Decided when a frame starts, so its duration is known exactly (the rules themselves are the
kernel's native core's, ``bench/bus/server/_delivery.c``, which asks :meth:`Confinement.injected`
whether an injected error hits the frame):

* **ACK error**: nobody else is attached to the line, so nobody drives the ACK slot. The
  transmitter sends an error flag from the ACK delimiter on.
* **Injected bit error** (``inject``): the transmitter sees a wrong bit halfway through the
  frame and sends an error flag from the next bit.

An error frame is the 6-bit flag and the 8-bit delimiter; then the 3-bit intermission. The
destroyed frame is delivered to nobody; the transmitter's TEC and the receivers' REC change by
the rules of :mod:`bench.bus.faults`, each port concerned gets an error record (``FLAG_ERROR``,
``ERROR_INFO``: its counters, its state, the kind of error) and the frame is retransmitted
automatically: at once for an error-active node, after 8 more bits of *suspend transmission*
for an error-passive one, and not until it has recovered for a bus-off one (a one-shot
sender's, CAN_disableRetry, is not: it is confirmed to it as aborted). Recovery counts
the occurrences of 11 recessive bits the bus-off node sees: the 11 after each frame (ACK
delimiter, EOF, intermission; or error delimiter and intermission) and each 11 bits of idle bus.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from bench.bus import protocol as p
from bench.bus.faults import STATE_CODES, ErrorState
from bench.bus.server.line import CanLine, Frame
from bench.bus.server.peer import Peer, Port

SUSPEND_TRANSMISSION_BITS = 8
RECESSIVE_RUN_BITS = 11


class Confinement:
    """Error decisions and fault confinement for the lines of one kernel."""

    def __init__(self, lines: list[CanLine], attached: list[list[tuple[Peer, Port]]],
                 notify: Callable[[Peer, bytes], None]) -> None:
        self.lines = lines
        self.attached = attached
        self.notify = notify  # queue a record for a peer (and wake it if it asked)
        # per line: [can_id | None, count, sender | None] (None: any)
        self.injections: list[list[list[Any]]] = [[] for _ in lines]
        self.bus_off: list[tuple[CanLine, Peer, Port]] = []

    def inject(self, line: int, can_id: int | None, count: int,
               sender: Peer | None = None) -> None:
        """The next ``count`` frames on ``line`` (of ``can_id``, from ``sender``) suffer a bit
        error."""
        self.injections[line].append([can_id, count, sender])

    # -- a frame starts --------------------------------------------------------------------

    def injected(self, line: int, frame: Frame) -> bool:
        """An injected bit error hits ``frame``, which has just started on ``line`` (one of the
        rules' count is used up)."""
        rules = self.injections[line]
        for rule in rules:
            if rule[0] in (None, frame.can_id) and rule[2] in (None, frame.sender):
                rule[1] -= 1
                if not rule[1]:
                    rules.remove(rule)
                return True
        return False

    # -- a frame ends --------------------------------------------------------------------
    # (a frame that went through: the native core counts a success on every attached port's
    # counters, and calls count_trailing while a node is bus-off)

    def on_failure(self, line: CanLine, frame: Frame) -> bool:
        """The counters and error records of a destroyed frame, and its retransmission; True
        if its sender is one-shot (CAN_disableRetry): it is not retried, and the caller
        confirms it to its sender as aborted."""
        t, kind = frame.end, frame.error
        assert kind is not None
        for peer, port in self.attached[line.index]:
            if peer is frame.sender:
                port.errors.transmit_error(ack_error=kind == p.ERROR_ACK)
                self._tell(peer, port, line, t, frame.can_id, p.FLAG_OWN, kind)
            elif kind == p.ERROR_BIT:
                port.errors.receive_error()
                self._tell(peer, port, line, t, frame.can_id, 0, kind)
        sender_port: Port | None = frame.port
        if sender_port is not None and sender_port.one_shot and not frame.sender.gone:
            self.count_trailing(line)
            return True
        if sender_port is None or frame.sender.gone:
            line.retry(frame, line.idle_at)
        elif sender_port.errors.state is ErrorState.BUS_OFF:
            frame.error = None
            sender_port.held.append(frame)
            sender_port.counted_until = t
            self.bus_off.append((line, frame.sender, sender_port))
        else:
            suspend = sender_port.errors.state is ErrorState.PASSIVE
            line.retry(frame, line.idle_at + (
                line.bits_to_ns(SUSPEND_TRANSMISSION_BITS) if suspend else 0))
        self.count_trailing(line)
        return False

    def _tell(self, peer: Peer, port: Port, line: CanLine, t: int, can_id: int, flags: int,
              kind: int) -> None:
        errors = port.errors
        info = p.ERROR_INFO.pack(min(errors.tec, 0xFFFF), errors.rec, STATE_CODES[errors.state],
                                 kind)
        self.notify(peer, p.pack_record(line.index, t, can_id, flags | p.FLAG_ERROR, 0, info))

    # -- bus-off recovery ------------------------------------------------------------------

    def count_trailing(self, line: CanLine) -> None:
        """The 11 recessive bits that end every frame and error frame."""
        if not self.bus_off:
            return
        for entry in [e for e in self.bus_off if e[0] is line]:
            _, _, port = entry
            port.errors.recessive_runs(1)
            port.counted_until = line.idle_at
            self._maybe_recovered(entry, line.idle_at)

    def count_idle(self, line: CanLine, until: int) -> None:
        """Bus-off nodes count the 11-bit runs of idle bus up to ``until``."""
        if not self.bus_off:
            return
        run = line.bits_to_ns(RECESSIVE_RUN_BITS)
        for entry in [e for e in self.bus_off if e[0] is line]:
            _, _, port = entry
            runs = max(0, (until - port.counted_until) // run)
            if runs:
                port.errors.recessive_runs(runs)
                port.counted_until += runs * run
                self._maybe_recovered(entry, port.counted_until)

    def _maybe_recovered(self, entry: tuple[CanLine, Peer, Port], t: int) -> None:
        line, peer, port = entry
        if port.errors.state is ErrorState.BUS_OFF:
            return
        self.bus_off.remove(entry)
        self._tell(peer, port, line, t, 0, p.FLAG_OWN, p.ERROR_RECOVERED)
        for frame in port.held:
            line.retry(frame, max(t, line.idle_at))
        port.held.clear()

    def held(self, line: CanLine) -> int:
        """Frames bus-off nodes keep back from ``line`` until they recover."""
        return sum(len(port.held) for held_line, _, port in self.bus_off if held_line is line)

    def next_recovery(self) -> int | None:
        """When the earliest bus-off node recovers if its line stays idle."""
        times = [
            port.counted_until + port.errors.runs_to_recovery * line.bits_to_ns(11)
            for line, _, port in self.bus_off if line.current is None
        ]
        return min(times) if times else None

    def on_instant(self, t: int) -> None:
        for line in sorted({entry[0] for entry in self.bus_off}, key=lambda ln: ln.index):
            if line.current is None:
                self.count_idle(line, t)
