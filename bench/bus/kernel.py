"""The co-simulation kernel: it owns the CAN lines and the clock, and moves bus time.

Bus time is an integer number of nanoseconds. The kernel advances from instant to instant;
an instant ``t`` is processed in two phases:

1. *open*: frames whose EOF ends at ``t`` leave the wire and are delivered (to observers
   right away, to timed participants with their next wake); every timed participant due at
   ``t`` (its own timer, or a frame it asked to be woken by) is sent ADVANCE(t) in one batch;
2. *close*, once every woken participant has yielded: each idle line arbitrates among all
   frames released by ``t``, so frames sent by several participants at the same instant enter
   the same arbitration.

In ``virtual`` clock mode the next instant is taken as soon as the last yield is in; in
``realtime`` mode the kernel first waits for the wall clock to reach it. Everything that
decides the order of events is a function of bus time and participant names, never of the
order in which sockets happen to become readable, so virtual runs are deterministic.
"""

from __future__ import annotations

import logging
import time
from typing import Any

import can

from bench.bus import protocol as p
from bench.bus.config import KernelConfig
from bench.bus.confinement import Confinement
from bench.bus.handlers import Handlers
from bench.bus.lag import LagHistogram
from bench.bus.line import NS_PER_S, CanLine, Frame
from bench.bus.peer import Peer, Port
from bench.bus.serial_links import SerialLinks
from bench.bus.signals import SignalBoard
from bench.bus.wakes import WakeQueue

log = logging.getLogger("bench.kernel")
NUMBERED_CHANNEL_FORMATS = (".blf", ".asc", ".trc", ".mf4")

INSTANTS_PER_POLL = 512  # instants processed before sockets are looked at again
BACKLOG_HIGH_WATER = 256  # packets queued to one receiver before virtual time waits for it
BACKLOG_LIMIT = 65536  # packets queued to a receiver that is dropped as hopelessly behind


class Kernel(Handlers):
    """One run of the simulated CAN network (see the module docstring)."""

    def __init__(self, config: KernelConfig) -> None:
        super().__init__(config.socket_path)
        self.config = config
        self.realtime = config.clock == "realtime"
        self.lines = [CanLine(s.name, s.bitrate, i) for i, s in enumerate(config.lines)]
        self.by_name = {line.name: line for line in self.lines}
        self.attached: list[list[tuple[Peer, Port]]] = [[] for _ in self.lines]
        # Per line, the ports that may accept a frame (not those filtering everything out).
        self.receivers: list[list[tuple[Peer, Port]]] = [[] for _ in self.lines]
        self.timed: list[Peer] = []
        self.wakes = WakeQueue()
        self.faults = Confinement(self.lines, self.attached, self.notify)
        self.signals = SignalBoard(self.notify)
        self.serial = SerialLinks(config.serial)
        self.now = 0
        self.awaiting = 0
        self.joined = 0
        self.instant_open = False
        self.held = config.participants > 0
        self.wall_start = time.monotonic()
        self.cpu_start = time.process_time()
        self.t0 = self.wall_start  # wall time of bus time 0 (realtime pacing)
        self.wall_due: float | None = None
        self.wall_end: float | None = None
        self.cpu_end: float | None = None
        self.lag = LagHistogram()
        self.departures: list[dict[str, Any]] = []
        self.ended: str | None = None
        self._bus_log: can.Listener | None = (
            can.Logger(str(config.log_path)) if config.log_path else None
        )
        # Binary and vendor formats number their channels: there a line is logged as its
        # index in the configuration (BLF/ASC/TRC show it as index + 1); text formats keep names.
        suffix = config.log_path.suffix.lower() if config.log_path else ""
        self._channel_of = ({line.name: i for i, line in enumerate(self.lines)}
                            if suffix in NUMBERED_CHANNEL_FORMATS else None)

    # -- the clock -----------------------------------------------------------------------

    def next_event(self) -> int | None:
        best = self.wakes.earliest()
        for due in (self.signals.next_event(), self.serial.next_event()):
            if due is not None and (best is None or due < best):
                best = due
        if self.faults.bus_off:
            recovery = self.faults.next_recovery()
            if recovery is not None and (best is None or recovery < best):
                best = recovery
        for line in self.lines:
            t = line.next_event()
            if t is not None and (best is None or t < best):
                best = t
        return None if best is None else max(best, self.now)

    def run_instants(self) -> bool:
        """Advance as far as allowed without waiting; True if more could be done at once."""
        self.wall_due = None
        until = self.config.until_ns
        # realtime: the sockets are read between any two instants, so that what arrived while
        # the kernel waited for the wall clock is in the ports before it arbitrates
        for _ in range(1 if self.realtime else INSTANTS_PER_POLL):
            if self.awaiting or self.ended:
                return False
            if self.instant_open:
                self.close_instant()
            if self.held or (self.backlog and self.backlogged()):
                return False
            t = self.next_event()
            if until is not None and (t is None or t > until):
                t = until  # nothing left before the end: the end itself is the next instant
                if not self.wait_for_wall(t):
                    self.now = until
                    self.end_run("end time reached")
                return False
            if t is None or self.wait_for_wall(t):
                return False
            self.open_instant(t)
        return True

    def wait_for_wall(self, t: int) -> bool:
        """Realtime: True (and the deadline noted) while the wall clock has not reached ``t``."""
        if not self.realtime:
            return False
        due = self.t0 + t / NS_PER_S
        if time.monotonic() < due:
            self.wall_due = due
            return True
        return False

    def open_instant(self, t: int) -> None:
        """Phase 1 of instant ``t``; phase 2 follows at once when nobody was woken."""
        self.now = t
        if self.faults.bus_off:
            self.faults.on_instant(t)
        self.signals.deliver_due(t)
        self.serial.deliver_due(t, self.notify)
        for line in self.lines:
            if line.current is not None and line.current.end == t:
                self.deliver(line, line.complete(t))  # type: ignore[arg-type]
        due = self.wakes.pop_due(t)
        for peer in due:
            peer.wake(t)
        self.awaiting += len(due)
        self.instant_open = True
        if not due:
            self.close_instant()

    def close_instant(self) -> None:
        for line in self.lines:
            started = line.arbitrate(self.now)
            if started is not None:
                self.faults.on_start(line, started)
        self.instant_open = False

    def notify(self, peer: Peer, record: bytes) -> None:
        """Queue a record for ``peer`` outside frame delivery (error frames, signals)."""
        peer.pending.append(record)
        if not peer.timed:
            self.undelivered.add(peer)

    def deliver(self, line: CanLine, frame: Frame) -> None:
        if frame.error is not None:
            self.log_frame(line, frame.end, None)
            self.faults.on_failure(line, frame)
            return
        self.faults.on_success(line, frame)
        t = frame.end
        record = p.pack_record(line.index, t, frame.can_id, frame.flags, frame.dlc, frame.data)
        sender = frame.sender
        if not sender.gone:  # the transmit confirmation, which also frees a queue slot
            sender.ports[line.index].in_flight -= 1
            sender.pending.append(
                p.pack_record(line.index, t, frame.can_id, frame.flags | p.FLAG_OWN, frame.dlc,
                              frame.data)
            )
            if not sender.timed:
                self.undelivered.add(sender)
        for peer, port in self.receivers[line.index]:
            if peer is sender or not port.accepts(frame.can_id, frame.extended):
                continue
            peer.pending.append(record)
            if port.wakes(frame.can_id, frame.extended):
                self.wakes.earlier(peer, t)
            if not peer.timed:
                self.undelivered.add(peer)
            elif len(peer.pending) >= p.MAX_RECORDS_PER_PACKET:
                peer.deliver_pending()
        if self.realtime:
            self.lag.add(time.monotonic() - (self.t0 + t / NS_PER_S))
        self.log_frame(line, t, frame)

    def log_frame(self, line: CanLine, t: int, frame: Frame | None) -> None:
        """Write a frame, or an error frame (``frame`` None), to the bus log."""
        if self._bus_log is None:
            return
        channel: str | int = (line.name if self._channel_of is None
                              else self._channel_of[line.name])
        if frame is None:
            msg = can.Message(timestamp=t / NS_PER_S, is_error_frame=True, channel=channel)
        else:
            msg = can.Message(
                timestamp=t / NS_PER_S, arbitration_id=frame.can_id,
                is_extended_id=frame.extended, is_remote_frame=frame.remote, dlc=frame.dlc,
                data=b"" if frame.remote else frame.data[: frame.dlc], channel=channel,
                is_rx=True,
            )
        self._bus_log(msg)

    def backlogged(self) -> bool:
        """A receiver is behind: virtual time waits for it; realtime reports it as lagging."""
        for peer in list(self.backlog):
            queued = len(peer.outq)
            if queued > BACKLOG_LIMIT:
                self.drop(peer, f"fell {queued} packets behind; disconnected", logging.ERROR)
                return True
            if queued > BACKLOG_HIGH_WATER:
                if self.realtime and not peer.lagging:
                    log.warning("participant %s is lagging: %d packets queued", peer.label, queued)
                peer.lagging = True
                if not self.realtime:
                    return True
            else:
                peer.lagging = False
        return False

    def end_run(self, reason: str) -> None:
        self.ended = reason
        self.wall_end = time.monotonic()
        self.cpu_end = time.process_time()
        for peer in list(self.peers.values()):
            peer.deliver_pending()
            peer.send(p.timed_packet(p.ENDED, self.now, reason.encode()))
        log.info("run ended at bus time %.6f s: %s", self.now / NS_PER_S, reason)

    # -- reporting ---------------------------------------------------------------------------

    def report(self) -> dict[str, Any]:
        wall = (self.wall_end or time.monotonic()) - self.wall_start
        report: dict[str, Any] = {
            "clock": self.config.clock,
            "bus_time_s": self.now / NS_PER_S,
            "wall_time_s": wall,
            "realtime_factor": (self.now / NS_PER_S) / wall if wall > 0 else 0.0,
            "kernel_cpu_s": (self.cpu_end or time.process_time()) - self.cpu_start,
            "lines": {line.name: line.report(self.now) for line in self.lines},
            "signals": {"names": self.signals.names, "updates": self.signals.published},
            "serial": self.serial.report(),
            "departures": self.departures,
            "ended": self.ended,
        }
        if self.realtime:
            report["delivery_lag_us"] = self.lag.summary()
        return report

    def close_log(self) -> None:
        if self._bus_log is not None:
            self._bus_log.stop()
            self._bus_log = None
