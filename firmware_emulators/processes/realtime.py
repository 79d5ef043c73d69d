"""A board on a real python-can bus (``--can A=socketcan:vcan0``), paced by the wall clock.

:class:`WallClockNode` gives a board what a kernel participant gives it — bus time in nanoseconds,
timers, CAN ports — but the time is ``time.monotonic()`` since start and the ports are python-can
buses of any interface, so the emulated node is a real socket on that bus and real tools and
adapters see it. Frames an ISR outputs are sent when the wall clock reaches the end of the ISR; the
transmit confirmation is the moment the interface accepted the frame. Timing here is only as good as
the operating system's scheduling: check it statistically. Error counters are not known through
python-can; the controller stays error-active unless the interface raises. Serial links need the
kernel and are refused clearly. With ``--socket`` (a system's line moved to a python-can bus,
``hil-bench run --bus``) the plant's signals come from a realtime kernel
(:mod:`firmware_emulators.processes.kernel_signals`) and its bus time is the node's clock. Without
one there is no plant: an input the firmware binds is held at the value ``--param
signal.NAME=VALUE`` gives it (a bench-top fixture: a voltage on the pin), or refused clearly if none
is given; what the firmware drives on its outputs goes nowhere (it is kept as the last value
written). Several boards can share a process (:func:`run_nodes`): one wall clock, one python-can bus
per channel (:mod:`firmware_emulators.processes.realtime_bus`).
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Callable, Sequence
from typing import Any

from bench.errors import ConfigError
from bench.units import NS_PER_S as NS
from firmware_emulators.processes.kernel_signals import KernelSignals
from firmware_emulators.processes.realtime_bus import BusPort, SharedBuses


class HeldSignal:
    """A plant signal off the kernel: an input held at a fixed value, or an output that goes
    nowhere (the shape of a participant's signal for the board's pins)."""

    def __init__(self, name: str, value: float | None = None) -> None:
        self.name, self.value = name, value
        self.updates, self.updated_ns = 0, 0

    def publish(self, value: float, at_ns: int | None = None) -> None:
        self.value = float(value)
        self.updates += 1


class WallClockNode:
    """Timers and CAN ports for a board outside the kernel (see the module docstring)."""

    def __init__(self, name: str, held: dict[str, float] | None = None,
                 signals: KernelSignals | None = None, buses: SharedBuses | None = None
                 ) -> None:
        self.name = name
        self.held = dict(held or {})
        self.signals = signals  # the plant's signals from a realtime kernel, if there is one
        self.buses = SharedBuses() if buses is None else buses  # (shared in a packed process)
        self.started = time.monotonic()
        self.now = 0
        self.ports: list[BusPort] = []
        self._timers: list[tuple[int, int, Callable[[], None], int | None]] = []
        self._order = itertools.count()

    def _wall_ns(self) -> int:
        return int((time.monotonic() - self.started) * NS)

    def port(self, line: str, *, receive_own: bool = False, wake_on_rx: bool = False) -> BusPort:
        port = self.buses.port(self, line)
        self.ports.append(port)
        return port

    def serial(self, link: str) -> Any:
        raise ConfigError(f"serial link {link!r}: serial links are carried by the kernel only")

    def signal_in(self, name: str) -> Any:
        if name in self.held:
            return HeldSignal(name, self.held[name])
        if self.signals is not None:
            return self.signals.signal_in(name)
        raise ConfigError(f"signal {name!r}: off the kernel there is no plant; hold the "
                          f"input at a value with --param signal.{name}=VALUE")

    def signal_out(self, name: str) -> Any:
        return HeldSignal(name) if self.signals is None else self.signals.signal_out(name)

    def start_with_kernel(self) -> None:
        """Take the kernel's bus time as this node's clock, once it has started."""
        if self.signals is not None:
            self.started = self.signals.wait_for_start()
            self.signals.wait_for_inputs()
            self.now = self._wall_ns()

    def call_at(self, when_ns: int, callback: Callable[[], None]) -> None:
        heapq.heappush(self._timers, (max(when_ns, self.now), next(self._order), callback, None))

    def call_every(self, period_ns: int, callback: Callable[[], None],
                   first_ns: int | None = None) -> None:
        first = self.now + period_ns if first_ns is None else first_ns
        heapq.heappush(self._timers, (first, next(self._order), callback, period_ns))

    def run(self, duration_s: float | None = None, should_stop: Callable[[], bool] = bool
            ) -> None:
        """Serve timers, transmissions and receptions until ``duration_s`` or ``should_stop``
        (see :func:`run_nodes`)."""
        run_nodes([self], duration_s, should_stop)

    def leave(self) -> None:
        """Its firmware raised: no timer of it fires again, its ports go quiet."""
        self._timers.clear()
        for port in self.ports:
            self.buses.detach(port)
        self.ports.clear()

    def close(self) -> None:
        self.buses.close()
        if self.signals is not None:
            self.signals.close()


Failed = Callable[[WallClockNode], None]


def run_nodes(nodes: Sequence[WallClockNode], duration_s: float | None = None,
              should_stop: Callable[[], bool] = bool, failed: Failed | None = None) -> None:
    """Serve the boards of one process on one wall clock (the first node's, which every node
    took from the kernel or started with) until ``duration_s``, ``should_stop`` or the
    kernel's end of the run.

    The run is the half-open interval [0, duration_s): a timer due at the end itself does not
    fire, however late the last wake comes, so a periodic task runs a fixed number of times.
    Timers due at one moment fire in time order, then in the nodes' order. A firmware that
    raises ends its own node only when ``failed`` is given (which reports it); otherwise the
    exception ends the run.
    """
    clock = nodes[0]
    end = None if duration_s is None else int(duration_s * NS)
    buses = list({id(node.buses): node.buses for node in nodes}.values())
    signals = [node.signals for node in nodes if node.signals is not None]
    while not should_stop() and (end is None or clock.now < end):
        for link in signals:
            link.poll()
            if link.ended is not None:
                return
        deadlines = [node._timers[0][0] for node in nodes if node._timers]
        deadlines += [port.pending[0][0] for node in nodes for port in node.ports
                      if port.pending]
        target = min(deadlines + ([end] if end is not None else []), default=None)
        wait = 0.001 if target is None else max(0.0, (target - clock._wall_ns()) / NS)
        time.sleep(min(wait, 0.001))  # receive polling granularity: 1 ms at most
        now = clock._wall_ns()
        for node in nodes:
            node.now = now
        for shared in buses:
            shared.poll(now)
        for node in nodes:
            # frames released before now go out before any ISR that is due: after a stall
            # an ISR must find its mailbox confirmed, as the wire would have done long ago
            for port in node.ports:
                port.flush_due(now)
        fire_due(nodes, now, end, failed)
        now = clock._wall_ns()
        for node in nodes:
            for port in node.ports:
                port.flush_due(now)


def fire_due(nodes: Sequence[WallClockNode], now: int, end: int | None,
             failed: Failed | None) -> None:
    """Every timer due by ``now`` (and before ``end``), earliest first across the nodes."""
    while True:
        due = [(node._timers[0][0], k) for k, node in enumerate(nodes)
               if node._timers and node._timers[0][0] <= now
               and (end is None or node._timers[0][0] < end)]
        if not due:
            return
        node = nodes[min(due)[1]]
        when, _, callback, period = heapq.heappop(node._timers)
        if period is not None:
            when += period
            while when <= now:  # periods the wall clock already passed are lost
                when += period
            heapq.heappush(node._timers, (when, next(node._order), callback, period))
        if failed is None:
            callback()
            continue
        try:
            callback()
        except Exception:  # firmware is user code: its board leaves, the others run on
            failed(node)
            node.leave()
