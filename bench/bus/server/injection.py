"""Faults the kernel injects: on the wire (babble, error frames, bus-off) and to processes
(crash, hang), at exact bus times.

Each is applied when an instant opens, before anybody is woken at it: every participant has
yielded then, so what a fault does is a function of bus time alone and virtual runs stay
deterministic (the same spec, the same bus log, byte for byte).

* ``crash``: SIGKILL to the board's process, and it leaves the bus at that instant. Frames it
  had already handed to its controller still go out (the controller finishes its mailboxes).
* ``hang``: SIGSTOP, and the kernel neither wakes it nor hands it frames (a stopped CPU reads
  no mailbox); its controller still acknowledges frames. At the end of the duration SIGCONT,
  and it is woken at once: the timers it missed fire then, in order.
* ``babble``: a babbling idiot on the line, a frame of ID ``id`` always pending, from start
  to end.
* ``bus-off``: the board's frames on each of its lines suffer bit errors until its TEC passes
  255 (as many as its TEC needs, counted when the fault starts); the recovery is the
  protocol's (:mod:`bench.bus.server.confinement`).
* ``error-frames``: a bit error in the line's next frame (of ID ``id``), ``rate`` times a
  second.

What happened is in the kernel's report under ``faults``, with bus times.
"""

from __future__ import annotations

import heapq
import logging
import os
import random
import signal
from collections.abc import Callable, Iterable
from contextlib import suppress
from dataclasses import dataclass, field
from typing import Any

from bench.bus.fault_spec import FaultSpec
from bench.bus.protocol import SERIAL_BASE
from bench.bus.server.attachments import Attachments
from bench.bus.server.confinement import Confinement
from bench.bus.server.line import CanLine, Frame
from bench.bus.server.peer import Peer
from bench.bus.server.serial_links import SerialLinks
from bench.bus.server.wakes import WakeQueue
from bench.units import NS_PER_S

log = logging.getLogger("bench.kernel")
BABBLER = "babble"  # the babbling idiot's sender name in the line's statistics


@dataclass
class _Slot:
    in_flight: int = 0
    wake_on_tx: bool = False  # (the kernel's own sender is never woken)


@dataclass(eq=False)
class Babbler:
    """The babbling idiot: a sender the kernel itself is, with one frame always pending."""

    line: CanLine
    can_id: int
    dlc: int
    until: int | None
    timed: bool = True  # (the kernel's delivery treats it as a participant that is never woken)
    gone: bool = False
    pending: list[bytes] = field(default_factory=list)  # its transmit confirmations
    ports: dict[int, _Slot] = field(default_factory=dict)
    sent: int = 0

    def __post_init__(self) -> None:
        self.ports[self.line.index] = _Slot()

    def submit(self, t: int) -> None:
        self.sent += 1
        self.ports[self.line.index].in_flight += 1
        self.line.submit(Frame(self.can_id, 0, self.dlc, b"\xff" * self.dlc, False, False, t,
                               self, BABBLER, self.sent))


class Injector:
    """The kernel's schedule of faults (see the module docstring)."""

    def __init__(self, faults: Iterable[FaultSpec], lines: list[CanLine],
                 peers: Callable[[], Iterable[Peer]], drop: Callable[[Peer, str, int], None],
                 wakes: WakeQueue, attachments: Attachments, confinement: Confinement,
                 serial: SerialLinks) -> None:
        self.lines = {line.name: line for line in lines}
        self.serial = serial
        self.peers, self.drop, self.wakes = peers, drop, wakes
        self.attachments, self.confinement = attachments, confinement
        self._events: list[tuple[int, int, str, FaultSpec]] = []
        self._order = 0
        for fault in faults:
            self._push(fault.start_ns, "start", fault)
            if fault.end_ns is not None and HANDLERS[fault.kind][1] is not None:
                self._push(fault.end_ns, "end", fault)
        self.babblers: list[Babbler] = []
        self.stopped: dict[str, Peer] = {}
        self.record: list[dict[str, Any]] = []

    def _push(self, t: int, what: str, fault: FaultSpec) -> None:
        self._order += 1
        heapq.heappush(self._events, (t, self._order, what, fault))

    def next_event(self) -> int | None:
        return self._events[0][0] if self._events else None

    def apply_due(self, t: int) -> None:
        while self._events and self._events[0][0] <= t:
            _, _, what, fault = heapq.heappop(self._events)
            start, end = HANDLERS[fault.kind]
            handler = start if what == "start" else end
            assert handler is not None
            handler(self, t, fault)

    def after_deliveries(self, t: int) -> None:
        """A babbler whose frame went through queues the next one at once."""
        for babbler in self.babblers:
            if babbler.pending:
                babbler.pending.clear()
                if babbler.until is None or t < babbler.until:
                    babbler.submit(t)
        self.babblers = [b for b in self.babblers if b.until is None or t < b.until]

    def _note(self, t: int, fault: FaultSpec, event: str, **detail: Any) -> None:
        self.record.append({"fault": fault.text, "bus_time_s": t / NS_PER_S, "event": event,
                            **detail})
        log.info("fault %s at bus time %.6f s: %s", fault.text, t / NS_PER_S, event)

    def _peer(self, t: int, fault: FaultSpec) -> Peer | None:
        peer = next((q for q in self.peers() if q.greeted and q.name == fault.target), None)
        if peer is None:
            self._note(t, fault, "not injected", reason="no participant of that name is "
                       "connected")
        return peer

    def _alone_in_process(self, t: int, fault: FaultSpec, peer: Peer) -> bool:
        others = sorted(q.name for q in self.peers() if q.pid == peer.pid and q is not peer)
        if not peer.pid or others:
            self._note(t, fault, "not injected", reason=f"its process also carries "
                       f"{', '.join(others) or 'unknown participants'} (run it alone: "
                       "--placement per-board)")
            return False
        return True

    # -- the kinds -----------------------------------------------------------------------

    def _signal(self, t: int, fault: FaultSpec, peer: Peer, signum: int) -> bool:
        """Send ``signum`` to the peer's process; False (and noted) if it has already ended:
        the kernel outlives any fault."""
        try:
            os.kill(peer.pid, signum)
        except OSError as exc:
            self._note(t, fault, "not injected", reason=f"its process {peer.pid}: "
                       f"{exc.strerror or exc}")
            return False
        return True

    def _crash(self, t: int, fault: FaultSpec) -> None:
        peer = self._peer(t, fault)
        if peer is None or not self._alone_in_process(t, fault, peer) \
                or not self._signal(t, fault, peer, signal.SIGKILL):
            return
        self._note(t, fault, "crashed", pid=peer.pid)
        self.drop(peer, f"crashed (fault {fault.text})", logging.WARNING)

    def _hang(self, t: int, fault: FaultSpec) -> None:
        peer = self._peer(t, fault)
        if peer is None or not self._alone_in_process(t, fault, peer) \
                or not self._signal(t, fault, peer, signal.SIGSTOP):
            return
        self.wakes.schedule(peer, None)
        for index in peer.ports:
            if index < SERIAL_BASE:
                self.attachments.mute(peer, index)
        self.stopped[fault.target] = peer
        self._note(t, fault, "stopped", pid=peer.pid)

    def _hang_end(self, t: int, fault: FaultSpec) -> None:
        peer = self.stopped.pop(fault.target, None)
        if peer is not None and not peer.gone:
            self._resume(peer)
            self.wakes.schedule(peer, t)
            self._note(t, fault, "resumed", pid=peer.pid)

    def _resume(self, peer: Peer) -> None:
        with suppress(OSError):  # (a process that ended while stopped has nothing to resume)
            os.kill(peer.pid, signal.SIGCONT)
        for index in peer.ports:
            if index < SERIAL_BASE:
                self.attachments.unmute(peer, index)

    def release(self) -> None:
        """The run ends: every stopped process continues, so that it can end too."""
        for peer in self.stopped.values():
            if not peer.gone:
                self._resume(peer)
        self.stopped.clear()

    def _babble(self, t: int, fault: FaultSpec) -> None:
        babbler = Babbler(self.lines[fault.target], int(fault.params["id"]),
                          int(fault.params["dlc"]), fault.end_ns)
        babbler.submit(t)
        self.babblers.append(babbler)
        self._note(t, fault, "babbling starts")

    def _babble_end(self, t: int, fault: FaultSpec) -> None:
        self._note(t, fault, "babbling ends")  # (the babbler stops itself at its end)

    def _bus_off(self, t: int, fault: FaultSpec) -> None:
        peer = self._peer(t, fault)
        if peer is None:
            return
        for index, port in sorted(peer.ports.items()):
            if index >= SERIAL_BASE:
                continue
            errors = -(-(256 - port.errors.tec) // 8) if port.errors.tec <= 255 else 0
            if errors:
                self.confinement.inject(index, None, errors, peer)
            self._note(t, fault, "bit errors on its frames", errors=errors,
                       line=next(n for n, ln in self.lines.items() if ln.index == index))

    def _error_frames(self, t: int, fault: FaultSpec) -> None:
        can_id = int(fault.params["id"])
        self.confinement.inject(self.lines[fault.target].index, None if can_id < 0 else can_id,
                                1)
        step = round(NS_PER_S / float(fault.params["rate"]))
        if fault.end_ns is None or t + step < fault.end_ns:
            self._push(t + step, "start", fault)
        if t == fault.start_ns:
            self._note(t, fault, "bit errors start", every_us=step / 1000)

    def _serial_garbage(self, t: int, fault: FaultSpec) -> None:
        count, seed = int(fault.params["count"]), int(fault.params["seed"])
        self.serial.inject(fault.target, t, random.Random(f"noise:{seed}").randbytes(count))
        self._note(t, fault, "garbage on the link", bytes=count)

    def _serial_drop(self, t: int, fault: FaultSpec) -> None:
        self.serial.drop(fault.target, t, fault.end_ns, int(fault.params["every"]))
        self._note(t, fault, "bytes lost from now on")

    def _serial_drop_end(self, t: int, fault: FaultSpec) -> None:
        self._note(t, fault, "bytes flow again")


Handler = Callable[[Injector, int, FaultSpec], None]
# Each kind the kernel injects (fault_spec.KINDS, layer "kernel"): what its start does, and
# what its end does (None: the fault has no end here, or ends by itself)
HANDLERS: dict[str, tuple[Handler, Handler | None]] = {
    "crash": (Injector._crash, None),
    "hang": (Injector._hang, Injector._hang_end),
    "babble": (Injector._babble, Injector._babble_end),
    "bus-off": (Injector._bus_off, None),
    "error-frames": (Injector._error_frames, None),  # (it schedules its next burst itself)
    "serial-garbage": (Injector._serial_garbage, None),
    "serial-drop": (Injector._serial_drop, Injector._serial_drop_end),
}
