"""The co-simulation kernel: it owns the CAN lines and the clock, and moves bus time.

Bus time is an integer number of nanoseconds. The kernel advances from instant to instant;
an instant ``t`` is processed in two phases:

1. *open*: frames whose EOF ends at ``t`` leave the wire and are delivered (to observers
   right away, to timed participants with their next wake); every timed participant due at
   ``t`` (its own timer, or a frame it asked to be woken by) is sent ADVANCE(t) in one batch;
2. *close*, once every woken participant has yielded: each idle line arbitrates among all
   frames released by ``t``, so frames sent by several participants at the same instant enter
   the same arbitration.

In ``virtual`` clock mode the next instant is taken as soon as the last yield is in.
Everything that decides the order of events is a function of bus time and participant names,
never of the order in which sockets happen to become readable, so virtual runs are
deterministic.

In ``realtime`` mode the bus never waits for a participant: an instant opens when the wall
clock reaches it, wakes those due, and closes at once. Their frames come with their yields,
after the instant: one whose line has stayed idle since the bus time it asked for, and would
still be on the wire now, starts at that time, exactly as in virtual time
(:meth:`~bench.bus.server.line.CanLine.submit_late`); any other enters arbitration at the bus
time its packet reached the kernel's socket, as a node's frames reach its controller when its
CPU writes them. A participant's step longer than its time to its next wake is an overrun
(counted); it is woken, late, when it yields. A late participant misses its own deadlines
and delays nobody else's frames, as a late node on a real bus.

The whole loop is :meth:`Kernel.serve_forever`, read top to bottom; the sockets are a
:class:`~bench.bus.server.multiplexer.Multiplexer`, the answers to packets a
:class:`~bench.bus.server.requests.Requests`, both handed what to call. What the lines do at an
instant (frames ending and delivered, frames starting) is the native core's
(:class:`~bench.bus.server._core.Delivery`, C), for every instant; in virtual time it also takes
the instants at which nothing but lines take part (most of them) in a row, up to the next
instant that is anybody else's (:meth:`Kernel.run_quiet`).
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

from bench.bus import protocol as p
from bench.bus.config import KernelConfig
from bench.bus.lag import LagHistogram
from bench.bus.reports import KernelStats
from bench.bus.server._core import Delivery
from bench.bus.server.attachments import Attachments
from bench.bus.server.bus_log import BusLog
from bench.bus.server.clock import BusClock, Roster
from bench.bus.server.confinement import Confinement
from bench.bus.server.injection import Injector
from bench.bus.server.line import CanLine
from bench.bus.server.lookahead import Horizons
from bench.bus.server.multiplexer import Multiplexer
from bench.bus.server.native_yields import NativeYields
from bench.bus.server.peer import Connection, Peer
from bench.bus.server.requests import Requests
from bench.bus.server.serial_links import SerialLinks
from bench.bus.server.signals import SignalBoard
from bench.bus.server.wakes import WakeQueue
from bench.units import NS_PER_S

log = logging.getLogger("bench.kernel")

INSTANTS_PER_POLL = 512  # instants processed before sockets are looked at again
BACKLOG_HIGH_WATER = 256  # packets queued to one receiver before virtual time waits for it
BACKLOG_LIMIT = 65536  # packets queued to a receiver that is dropped as hopelessly behind
FINE_WAIT_S = 0.002  # a wall-clock wait this short is slept out, not left to epoll
WATCHDOG_CHECK_S = 0.05
NO_HORIZON = 2**63 - 1  # run_quiet with nothing but lines ahead
LAG_REPORT_WAIT_S = 1.0  # realtime: for the participants' lag reports after the end


class Kernel:
    """One run of the simulated CAN network (see the module docstring)."""

    def __init__(self, config: KernelConfig) -> None:
        self.config = config
        self.realtime = config.clock == "realtime"
        self.clock = BusClock(self.realtime)
        self.roster = Roster(config.participants)
        self.lines = [CanLine(s.name, s.bitrate, i) for i, s in enumerate(config.lines)]
        self.attachments = Attachments(len(self.lines))
        self.wakes = WakeQueue()
        self.faults = Confinement(self.lines, self.attachments.attached, self.notify)
        self.undelivered: set[Peer] = set()  # observers with records not yet packed
        self.signals = SignalBoard(self.undelivered, p.SIGNAL_LINE)
        self.serial = SerialLinks(config.serial)
        self.requests = Requests(config, self.clock, self.roster, self.wakes, self.lines,
                                 self.attachments, self.faults, self.signals, self.serial,
                                 self.report)
        self.mux = Multiplexer(config.socket_path, self.realtime, self.requests.receive,
                               self.requests.forget, lambda: self.clock.now, self.undelivered)
        self.injector = Injector(config.faults, self.lines, self.mux.peers.values,
                                 self.mux.drop, self.wakes, self.attachments, self.faults,
                                 self.serial)
        self.injecting = bool(config.faults)  # (read per instant)
        self.horizons = Horizons(self.lines, self.signals, self.serial)
        self.wake_instants = 0
        self.instant_open = False
        self.wall_due: float | None = None  # realtime: the wall time the next instant is due
        self.wall_end: float | None = None
        self.cpu_end: float | None = None
        self.lag = LagHistogram()
        self.bus_log = BusLog(config.log_path, self.lines) if config.log_path else None
        self.delivery = Delivery(
            self.lines, self.faults, self.wakes.earlier, self.undelivered, self.mux.backlog,
            self.bus_log.sink if self.bus_log else None,
            self.delivered if self.realtime else None, own_flag=p.FLAG_OWN,
            max_records=p.MAX_RECORDS_PER_PACKET, error_ack=p.ERROR_ACK, error_bit=p.ERROR_BIT,
            now_marker=p.NOW, serial_base=p.SERIAL_BASE, signal_line=p.SIGNAL_LINE,
            flag_extended=p.FLAG_EXTENDED, flag_remote=p.FLAG_REMOTE, signals=self.signals)
        self.attachments.on_update = self.delivery.set_peers
        self.requests.delivery = self.delivery
        if not self.realtime:
            self.mux.native = NativeYields(self.delivery, self.requests, self.clock,
                                           self.mux.drop).take
        self._watchdog_checked = 0.0
        self.waiting_on_receiver = False  # virtual time holds for a receiver's backlog

    @property
    def socket_path(self) -> Path:
        return self.mux.socket_path

    def listen(self) -> None:
        self.mux.listen()

    def install_signal_handlers(self) -> None:
        self.mux.install_signal_handlers()

    # -- the loop --------------------------------------------------------------------------

    def serve_forever(self) -> None:
        """Run until the end time, a signal, or every participant gone with no end time."""
        clock, mux = self.clock, self.mux
        while not (clock.ended or mux.stop_reason):
            more = self.run_instants()
            if self.bus_log is not None:
                self.bus_log.flush()
            mux.flush_observers()
            reaped = mux.update_interest()  # reaping may have accepted frames: look again
            if clock.ended or mux.stop_reason:
                break
            mux.poll(0 if more or reaped else self.fine_timeout())
            self.check_watchdog()
        if not clock.ended:
            self.end_run(mux.stop_reason or "stopped")
        mux.drain(1.0)
        if self.realtime:
            self.await_lag_reports(LAG_REPORT_WAIT_S)

    def run_instants(self) -> bool:
        """Advance as far as allowed without waiting; True if more could be done at once."""
        self.wall_due = None
        until = self.config.until_ns
        roster, mux = self.roster, self.mux
        # realtime: the sockets are read between any two instants, so that what was sent while
        # the kernel waited for the wall clock is in the ports before it arbitrates
        left = 1 if self.realtime else INSTANTS_PER_POLL
        while left > 0:
            if self.clock.ended or (roster.awaiting and not self.realtime):
                return False
            if self.instant_open:
                self.close_instant()
            if roster.held or (mux.backlog and self.backlogged()):
                return False
            if not (self.realtime or self.injecting or self.faults.bus_off):
                done, opened = self.run_quiet(left)
                left -= done + opened
                if done or opened:
                    continue
            t = self.next_event()
            if until is not None and (t is None or t > until):
                t = until  # nothing left before the end: the end itself is the next instant
                if not self.wait_for_wall(t):
                    self.clock.now = until
                    self.end_run("end time reached")
                return False
            if t is None or self.wait_for_wall(t):
                return False
            self.open_instant(t)
            left -= 1
        return True

    def run_quiet(self, budget: int) -> tuple[int, bool]:
        """Virtual time: the instants before the next one that is not only the lines' (a
        wake, a signal or serial byte, the end), up to ``budget`` of them, in C; how many, and
        whether the last was left open because a frame woke somebody (then its wakes
        follow here)."""
        horizon = self.next_event(lines=False)
        until = self.config.until_ns
        if until is not None and (horizon is None or horizon > until):
            horizon = until + 1
        now, done, opened = self.delivery.run_quiet(
            self.clock.now, NO_HORIZON if horizon is None else horizon, budget)
        self.clock.now = now
        if opened:
            self.wake_due(now)
        return done, opened

    def next_event(self, lines: bool = True) -> int | None:
        """The next instant (the next thing that is not a line's with ``lines`` false)."""
        best = self.wakes.earliest()
        for due in (self.signals.next_event(), self.serial.next_event()):
            if due is not None and (best is None or due < best):
                best = due
        if self.injecting:
            due = self.injector.next_event()
            if due is not None and (best is None or due < best):
                best = due
        if self.faults.bus_off:
            recovery = self.faults.next_recovery()
            if recovery is not None and (best is None or recovery < best):
                best = recovery
        for line in self.lines if lines else ():
            t = line.next_event()
            if t is not None and (best is None or t < best):
                best = t
        return None if best is None else max(best, self.clock.now)

    def wait_for_wall(self, t: int) -> bool:
        """Realtime: True (and the deadline noted) while the wall clock has not reached ``t``."""
        if not self.realtime:
            return False
        due = self.clock.wall_of(t)
        if time.monotonic() < due:
            self.wall_due = due
            return True
        return False

    def open_instant(self, t: int) -> None:
        """Phase 1 of instant ``t``; phase 2 follows at once when nobody was woken."""
        self.clock.now = t
        if self.injecting:
            self.injector.apply_due(t)  # before anybody is woken: a function of bus time
        if self.faults.bus_off:
            self.faults.on_instant(t)
        self.signals.deliver_due(t)
        self.serial.deliver_due(t, self.notify, self.wakes.earlier)
        self.delivery.complete_all(t)
        self.wake_due(t)

    def wake_due(self, t: int) -> None:
        """The rest of instant ``t`` once its frames are delivered: who is due is woken."""
        if self.injecting:
            self.injector.after_deliveries(t)
        due = self.wakes.pop_due(t)
        self.wake_instants += bool(due)
        if self.realtime:
            due = self.requests.lateness.still_busy(due)
            for peer in due:
                peer.wake(t)
        else:  # Peer.wake's, in C: bench/bus/server/_yields.c
            if not (self.injecting or self.faults.bus_off):  # (those move what may come)
                self.horizons.grant(due, t, self.config.until_ns)
            self.delivery.wake(due, t, time.monotonic(), p.ADVANCE, p.MAX_RECORDS_PER_PACKET)
        self.roster.awaiting += len(due)
        self.instant_open = True
        if not due or self.realtime:  # realtime: the bus does not wait for their yields
            self.close_instant()

    def close_instant(self) -> None:
        self.delivery.arbitrate_all(self.clock.now)
        self.instant_open = False

    def poll_timeout(self) -> float | None:
        now = time.monotonic()
        deadlines = [now + WATCHDOG_CHECK_S] if (self.roster.awaiting
                                                 or self.waiting_on_receiver) else []
        if self.wall_due is not None:
            deadlines.append(self.wall_due)
        return max(0.0, min(deadlines) - now) if deadlines else None

    def fine_timeout(self) -> float | None:
        """epoll counts whole milliseconds, which would make realtime frames late by up to
        1 ms: a short wait for the wall clock is waited out precisely instead (slept, or, while
        a woken participant may yield meanwhile, waited for on its socket with select's
        microseconds)."""
        timeout = self.poll_timeout()
        if timeout is not None and 0 < timeout < FINE_WAIT_S:
            if self.roster.awaiting:
                self.mux.wait_precisely(timeout)
            else:
                time.sleep(timeout)
            return 0.0
        return timeout

    def check_watchdog(self) -> None:
        """Every WATCHDOG_CHECK_S at most (a scan of all peers is not free in lockstep)."""
        now = time.monotonic()
        if not self.roster.awaiting or now - self._watchdog_checked < WATCHDOG_CHECK_S:
            return
        self._watchdog_checked = now
        watchdog_s = self.config.watchdog_s
        for peer in self.roster.overdue(watchdog_s):
            self.mux.drop(peer, f"did not yield within {watchdog_s:g} s of wall time (watchdog)",
                          logging.ERROR)

    def backlogged(self) -> bool:
        """A receiver is behind: virtual time waits for it (but not for one that takes
        nothing: :meth:`stalled`); realtime reports it as lagging."""
        self.waiting_on_receiver = False
        for conn in list(self.mux.backlog):
            queued = len(conn.outq)
            if queued > BACKLOG_LIMIT:
                self.mux.drop_connection(conn, f"fell {queued} packets behind; disconnected",
                                         logging.ERROR)
                return True
            if queued > BACKLOG_HIGH_WATER:
                if self.realtime and not conn.lagging:
                    log.warning("participant %s is lagging: %d packets queued", conn.label, queued)
                conn.lagging = True
                if not self.realtime and not self.stalled(conn, queued):
                    self.waiting_on_receiver = True
                    return True
            else:
                conn.lagging, conn.stuck_since = False, None
        return False

    def stalled(self, conn: Connection, queued: int) -> bool:
        """Virtual time waits for a receiver that is behind, for as long as it takes packets;
        one that takes none for the watchdog's time (an observer that opened a line and does
        not read it) would hold the run forever: it is dropped with a line naming it, and the
        run goes on without it (True)."""
        now = time.monotonic()
        if conn.stuck_since is None or queued < conn.stuck_depth:
            conn.stuck_since, conn.stuck_depth = now, queued
            return False
        if now - conn.stuck_since <= self.config.watchdog_s:
            return False
        self.mux.drop_connection(conn, f"took none of the {queued} packets queued for it within "
                            f"{self.config.watchdog_s:g} s of wall time (a receiver must read "
                            "what it opened); disconnected, the run goes on", logging.ERROR)
        return True

    def await_lag_reports(self, seconds: float) -> None:
        """Realtime: each timed participant on a line sends what it measured of its frames'
        lag when it hears of the end; up to ``seconds`` for those still connected."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline and any(
                peer.timed and peer.ports and not peer.lag_reported and not peer.gone
                for peer in self.mux.peers.values()):
            self.mux.poll(max(0.0, deadline - time.monotonic()))

    def end_run(self, reason: str) -> None:
        self.clock.ended = reason
        self.mux.closing = True
        self.wall_end = time.monotonic()
        self.cpu_end = time.process_time()
        self.injector.release()  # a stopped process must be able to end with the rest
        for peer in list(self.mux.peers.values()):
            peer.deliver_pending()
            peer.send(p.timed_packet(p.ENDED, self.clock.now, reason.encode()))
        log.info("run ended at bus time %.6f s: %s", self.clock.now / NS_PER_S, reason)

    # -- frames to participants ------------------------------------------------------------

    def notify(self, peer: Peer, record: bytes) -> None:
        """Queue a record for ``peer`` outside frame delivery (error frames, signals)."""
        peer.pending.append(record)
        if not peer.timed:
            self.undelivered.add(peer)

    def delivered(self, t: int) -> None:
        """Realtime: a frame that ended at ``t`` was delivered now (the native delivery calls
        this for each)."""
        self.lag.add(time.monotonic() - self.clock.wall_of(t))

    # -- the end ---------------------------------------------------------------------------

    def report(self) -> KernelStats:
        clock = self.clock
        wall = (self.wall_end or time.monotonic()) - clock.wall_start
        report: KernelStats = {
            "clock": self.config.clock,
            "bus_time_s": clock.now / NS_PER_S,
            "wall_time_s": wall,
            "realtime_factor": (clock.now / NS_PER_S) / wall if wall > 0 else 0.0,
            "kernel_cpu_s": (self.cpu_end or time.process_time()) - clock.cpu_start,
            "wake_instants": self.wake_instants,
            "lines": {line.name: line.report(clock.now, self.faults.held(line))
                      for line in self.lines},
            "signals": {"names": self.signals.names, "updates": self.signals.published},
            "serial": self.serial.report(),
            "departures": self.requests.departures,
            "faults": self.injector.record,
            "ended": clock.ended,
        }
        if self.realtime:
            report["delivery_lag_us"] = self.lag.summary()
            report["participant_steps_us"] = self.requests.lateness.step_report()
            report["receiver_lag_us"] = self.requests.lateness.receiver_lag
        return report

    def close(self) -> None:
        """Close the bus log and every socket."""
        if self.bus_log is not None:
            self.bus_log.stop()
            self.bus_log = None
        self.mux.close()
