"""How far a woken participant may run ahead on its own events (virtual time): its horizon.

In lock-step every event of every participant is an instant: the kernel wakes it and waits for
its yield, a round trip. A board whose ISR starts ADC conversions and whose end-of-conversion
ISR sends the frame costs three more of them a cycle, for events nothing else on the bus can
see or change. A participant that asks for horizons (HELLO's ``HELLO_LOOKAHEAD``: the C
boards' runtime) gets, with each wake, a HORIZON record: the earliest bus time at which
anything could still reach it. Until then it may handle its own events in the same wake, the
same way it would at their own wakes, since no record could have come with them. What it
does with it is its own rule (c_board/src/board.c: only until it gives the bus anything).

What could reach it, and so bounds the horizon:

* a frame's end on any line (one on the wire, or one not sent yet: no frame or error reaches
  anybody sooner than 36 bit times after it starts, and none starts before now);
* a signal update queued for its time, and the next wake of any timed publisher of a signal it
  subscribes to (none of them woken now: their values published now reach it at its next wake,
  which a horizon would skip; no untimed publisher at all), or for one woken now that declared
  a lead (AHEAD: a plant publishes what its sensors show after its next step), its wake plus
  the lead, which the kernel holds it to;
* a serial byte (queued, or written from now on), a fault the kernel injects, a bus-off, the
  run's end.

It is conservative (any line's frames, any signal's updates); it never lets a participant
miss what a wake would have handed it, so every bus log stays what lock-step gives.
"""

from __future__ import annotations

from bench.bus import protocol as p
from bench.bus.server.line import CanLine
from bench.bus.server.peer import Peer
from bench.bus.server.serial_links import SerialLinks
from bench.bus.server.signals import SignalBoard

EARLIEST_BITS = 36  # SOF to the ACK slot of the shortest frame: no end or error comes sooner
UNBOUNDED = 2**63 - 1  # (nothing bounds it: not even an end time)


class Horizons:
    def __init__(self, lines: list[CanLine], signals: SignalBoard, serial: SerialLinks) -> None:
        self.lines, self.signals, self.serial = lines, signals, serial
        self.soonest_frame = min((line.bits_to_ns(EARLIEST_BITS) for line in lines),
                                 default=None)
        self.soonest_byte = min(serial.byte_ns, default=None)

    def common(self, now: int, until: int | None) -> int | None:
        """What bounds every participant's horizon at ``now`` (None: nothing does)."""
        bounds: list[int | None] = [until, self.signals.next_event(), self.serial.next_event()]
        bounds += [line.next_event() for line in self.lines]
        for soonest in (self.soonest_frame, self.soonest_byte):
            bounds.append(None if soonest is None else now + soonest)
        return min((b for b in bounds if b is not None), default=None)

    def grant(self, due: list[Peer], now: int, until: int | None) -> None:
        """Queue each lookahead participant of ``due`` its HORIZON record (before its wake)."""
        woken = [peer for peer in due if peer.lookahead]
        if not woken:
            return
        common = self.common(now, until)
        due_set = set(due)
        for peer in woken:
            horizon = common
            for source in self.signals.sources.get(peer, ()):
                if not source.timed:
                    horizon = now
                    break
                # a value a publisher woken now publishes for now reaches the peer at its next
                # wake: none runs ahead of it, unless it holds its values from a lead on
                bound = now + source.publish_lead if source in due_set else source.next_wake
                if bound is not None and (horizon is None or bound < horizon):
                    horizon = bound
                if horizon is not None and horizon <= now:
                    break
            if horizon is None:
                horizon = UNBOUNDED
            if horizon > now:
                peer.pending.append(p.pack_record(p.HORIZON_LINE, horizon, 0, 0, 0, b""))
