"""The CPU of a board: timer interrupts, the execution time of ISRs, load and overruns.

One core executes interrupt service routines one at a time, without nesting, as a C2000 does
with a single interrupt group. An ISR triggered at ``t`` starts when the CPU is free
(``max(t, busy_until)``; its body then runs at that bus time, reading inputs and mailboxes as
they are then) and lasts its declared cost in cycles (a constant, or a function
evaluated after the body ran, so it can depend on the work done) plus what the body charged
(``cpu.charge``: an SPI transfer, say). Everything the ISR outputs — CAN frames, serial bytes,
pin writes — leaves at its end, ``start + cycles / f_clk``. An ISR that ends after its next
trigger has overrun its period (a real board misses that deadline); a trigger that comes while
the previous instance of the same ISR is still pending is lost, as a pending interrupt flag
can only be set once.

On the wall clock (a board on a python-can bus) the host may run a waiting ISR later than the
moment the CPU became free. The model's ISR still starts at that moment, ``busy_until``: its
body runs when the host gets to it, and its outputs leave at the model's end, at once if that
has passed. So an overrun is always the model's own (cycles that do not fit the period, ISRs
queued behind each other), never the host's scheduling, which is judged where it shows (the
lag, the late cycles, the periods on the wall clock), as for a timer interrupt the host wakes
late. In virtual time the ISR runs exactly when the CPU becomes free, so nothing changes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from bench.bus.reports import CpuStats
from bench.errors import ConfigError
from bench.units import NS_PER_S
from firmware_emulators.hal.node import Node

Cost = int | Callable[[], int]
Output = Callable[[int], None]  # called with the bus time at which the output leaves



@dataclass
class Isr:
    """A registered interrupt service routine and its counters."""

    name: str
    body: Callable[[], None]
    cost: Cost
    period_ns: int | None = None
    runs: int = 0
    overruns: int = 0
    lost: int = 0
    pending: bool = False  # triggered, waiting for the CPU (its interrupt flag is set)
    # Hardware started by the timer event itself (an ADC start of conversion), at the trigger
    # instant, whether or not the CPU is free to run the ISR.
    triggers: list[Callable[[int], object]] = field(default_factory=list)
    worst_ns: int = 0


class Cpu:
    """The execution-time model of one core at ``clock_hz``."""

    def __init__(self, node: Node, clock_hz: int, timers: int = 3) -> None:
        self.node = node
        self.clock_hz = clock_hz
        self.max_timers = timers
        self.timers: list[Isr] = []
        self.busy_until = 0
        self.busy_ns = 0
        self._charged = 0
        self._outputs: list[Output] | None = None  # set while an ISR body runs

    def cycles_to_ns(self, cycles: int) -> int:
        return -(-cycles * NS_PER_S // self.clock_hz)  # ceiling: a partial cycle still costs

    def timer(self, name: str, period_ns: int, body: Callable[[], None], cost: Cost,
              first_ns: int = 0) -> Isr:
        """CPU timer ``len(self.timers)``: its interrupt every ``period_ns`` from ``first_ns``."""
        if len(self.timers) >= self.max_timers:
            raise ConfigError(
                f"all {self.max_timers} CPU timers are in use "
                f"({', '.join(isr.name for isr in self.timers)})"
            )
        isr = Isr(name, body, cost, period_ns)
        self.timers.append(isr)
        self.node.call_every(period_ns, lambda: self.interrupt(isr), first_ns=first_ns)
        return isr

    def interrupt(self, isr: Isr) -> None:
        """The interrupt of ``isr`` fires now: run it now, or when the CPU becomes free."""
        for trigger in isr.triggers:
            trigger(self.node.now)
        if isr.pending:
            isr.lost += 1  # its flag is still set from the previous trigger: this one is lost
            return
        self._start(isr, self.node.now)

    def _start(self, isr: Isr, trigger: int) -> None:
        now = self.node.now
        if self.busy_until > now:  # another ISR is running: the body runs when it ends
            isr.pending = True
            self.node.call_at(self.busy_until, lambda: self._start(isr, trigger))
            return
        start = max(trigger, self.busy_until)  # now, but where the host ran it late (docstring)
        isr.pending = False
        self._charged = 0
        self._outputs = []
        try:
            isr.body()
            cycles = (isr.cost() if callable(isr.cost) else isr.cost) + self._charged
        finally:
            outputs, self._outputs = self._outputs, None
        end = start + self.cycles_to_ns(cycles)
        self.busy_until = end
        self.busy_ns += end - start
        isr.runs += 1
        isr.worst_ns = max(isr.worst_ns, end - trigger)
        if isr.period_ns is not None and end > trigger + isr.period_ns:
            isr.overruns += 1
        for output in outputs:
            output(end)

    def charge(self, cycles: int) -> None:
        """Add ``cycles`` to the running ISR (peripheral waits, loops over data)."""
        self._charged += cycles

    def emit(self, output: Output) -> None:
        """Do ``output`` when the running ISR ends, or now outside an ISR."""
        if self._outputs is None:
            output(self.node.now)
        else:
            self._outputs.append(output)

    @property
    def load(self) -> float:
        """Busy time over elapsed bus time since start (counting work already committed)."""
        now = self.node.now
        if now <= 0:
            return 0.0
        return min(1.0, (self.busy_ns - max(0, self.busy_until - now)) / now)

    def report(self) -> CpuStats:
        return {
            "load": self.load,
            "isrs": {
                isr.name: {"runs": isr.runs, "overruns": isr.overruns, "lost": isr.lost,
                           "worst_us": isr.worst_ns / 1000}
                for isr in self.timers
            },
        }
