"""The CPU of a Python board: timer interrupts, the execution time of ISRs, load and overruns.

The model is the board model's (``firmware_emulators/c_board/src/model_cpu.c``, bound here
through :mod:`firmware_emulators.hal._model`), the one C boards run: one core executes ISRs one
at a time, without nesting. An ISR triggered at ``t`` starts when the CPU is free (its body then
runs at that bus time, reading inputs and mailboxes as they are then) and lasts its declared
cost in cycles (a constant, or a function evaluated after the body ran, so it can depend on the
work done) plus what the body charged (``cpu.charge``: an SPI transfer, say). Everything the ISR
outputs — CAN frames, serial bytes, pin writes — leaves at its end, ``start + cycles / f_clk``.
An ISR that ends after its next trigger has overrun its period (a real board misses that
deadline); a trigger that comes while the previous instance of the same ISR is still pending is
lost, as a pending interrupt flag can only be set once. Two ISRs waiting for the CPU run in the
order of their timers (0 first), as the chip's interrupt priorities have it.

On the wall clock (a board on a python-can bus) the host may run a waiting ISR later than the
moment the CPU became free. The model's ISR still starts at that moment: its body runs when the
host gets to it, and its outputs leave at the model's end, at once if that has passed. So an
overrun is always the model's own (cycles that do not fit the period, ISRs queued behind each
other), never the host's scheduling, which is judged where it shows (the lag, the late cycles,
the periods on the wall clock). A timer the host wakes late interrupts once for the latest
period it missed (the participant counts the periods skipped).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from bench.bus.protocol import FILTER_EXT, FILTER_WAKE, FLAG_ABORT, FLAG_EXTENDED
from bench.bus.reports import CpuStats
from bench.errors import ConfigError
from bench.units import NS_PER_S
from firmware_emulators.hal._model import Model
from firmware_emulators.hal.node import Node

Cost = int | Callable[[], int]
Output = Callable[[int], None]  # called with the bus time at which the output leaves
SCI_LINE = 0x100  # the model's line of SCI module k is SCI_LINE + k (CAN's are 0 and 1)
VECTORS = (0x0107, 0x0D00, 0x0E00)  # CPU timers 0, 1, 2: INT_TIMER0 (PIE 1.7), INT13, INT14


@dataclass(eq=False)
class Isr:
    """A registered interrupt service routine; its counters are the model's."""

    name: str
    body: Callable[[], None]
    cost: Cost
    period_ns: int | None = None
    # Hardware started by the timer event itself (an ADC start of conversion), at the trigger
    # instant, whether or not the CPU is free to run the ISR.
    triggers: list[Callable[[int], object]] = field(default_factory=list)
    cpu: Cpu | None = None
    index: int = -1

    def add_trigger(self, start: Callable[[int], object]) -> None:
        """Start ``start(t)`` at each trigger of its timer, at the trigger's bus time."""
        assert self.cpu is not None
        self.triggers.append(start)
        self.cpu.model.notify(self.index)

    def _stats(self) -> tuple[int, int, int, int]:
        assert self.cpu is not None
        return self.cpu.model.isr(self.index)

    @property
    def runs(self) -> int:
        return self._stats()[0]

    @property
    def overruns(self) -> int:
        return self._stats()[1]

    @property
    def lost(self) -> int:
        return self._stats()[2]

    @property
    def worst_ns(self) -> int:
        return self._stats()[3]


class Cpu:
    """The execution-time model of one core at ``clock_hz`` (``part``: for the model's name;
    ``search_high_first``: the eCAN's receive search, for the CAN modules on the model)."""

    def __init__(self, node: Node, clock_hz: int, timers: int = 3, part: str = "",
                 search_high_first: bool = False) -> None:
        self.node = node
        self.clock_hz = clock_hz
        self.max_timers = timers
        self.timers: list[Isr] = []
        self._by_index: dict[int, Isr] = {}
        self._outputs: list[Output] | None = None  # set while an ISR body runs
        self._armed: set[int] = set()  # bus times the node will wake the model at
        self._skipped = 0  # timer periods the model was woken too late for, passed on
        self.ports: dict[int, Any] = {}  # CAN module -> its port (a kernel's, or python-can's)
        self.serial: dict[int, Any] = {}  # SCI_LINE + module -> its serial link's endpoint
        self.model = Model(part, clock_hz, search_high_first, self)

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
        if period_ns <= 0:
            raise ConfigError("a timer period must be positive")
        isr = Isr(name, body, cost, period_ns, cpu=self)
        number = len(self.timers)
        isr.index = self.model.timer(number, period_ns, max(first_ns, self.node.now),
                                     VECTORS[number])
        self.timers.append(isr)
        self._by_index[isr.index] = isr
        self.arm()
        return isr

    # --- what the model asks of its host (firmware_emulators/hal/_model.c) ---

    def run_isr(self, index: int) -> int:
        isr = self._by_index[index]
        self._outputs = []
        isr.body()
        if not self._outputs:
            self._outputs = None  # nothing waits for its end (the model calls isr_ended if so)
        return isr.cost() if callable(isr.cost) else isr.cost

    def isr_ended(self, index: int, end: int) -> None:
        outputs, self._outputs = self._outputs or [], None
        for output in outputs:
            output(end)

    def triggered(self, index: int) -> None:
        for trigger in self._by_index[index].triggers:
            trigger(self.node.now)

    def send(self, module: int, t: int, can_id: int, flags: int, dlc: int, data: bytes) -> None:
        if module >= SCI_LINE:
            self.serial[module].write(data[:dlc], at_ns=t)
            return
        port = self.ports[module]
        if flags & FLAG_ABORT:
            port.abort_frames(can_id, bool(flags & FLAG_EXTENDED), at_ns=t)
        else:
            port.send_frame(can_id, data, bool(flags & FLAG_EXTENDED), at_ns=t)

    def filters(self, module: int, entries: list[tuple[int, int, int]]) -> None:
        self.ports[module].set_filters([
            {"can_id": can_id, "can_mask": mask, "extended": bool(kind & FILTER_EXT)}
            for can_id, mask, kind in entries if not kind & FILTER_WAKE])

    # --- the node's clock ---

    def arm(self) -> None:
        """Have the node wake the model at its next event."""
        when = self.model.next_event()
        if when >= 0 and when not in self._armed:
            self._armed.add(when)
            self.node.call_at(when, lambda: self._wake(when))

    def _wake(self, when: int) -> None:
        self._armed.discard(when)
        self.model.run(self.node.now)
        skipped = self.model.skipped_periods - self._skipped
        if skipped and hasattr(self.node, "skipped_periods"):  # a participant counts them
            self.node.skipped_periods += skipped  # (its lag report: real time only)
        self._skipped += skipped
        self.arm()

    def charge(self, cycles: int) -> None:
        """Add ``cycles`` to the running ISR (peripheral waits, loops over data)."""
        self.model.charge(cycles)

    def emit(self, output: Output) -> None:
        """Do ``output`` when the running ISR ends, or now outside an ISR."""
        if self._outputs is None:
            output(self.node.now)
        else:
            if not self._outputs:
                self.model.output()
            self._outputs.append(output)

    @property
    def busy_until(self) -> int:
        return int(self.model.busy_until)

    @property
    def busy_ns(self) -> int:
        return int(self.model.busy_ns)

    @property
    def load(self) -> float:
        """Busy time over elapsed bus time since start (counting work already committed)."""
        return float(self.model.load(self.node.now))

    def report(self) -> CpuStats:
        return {
            "load": self.load,
            "isrs": {
                isr.name: {"runs": isr.runs, "overruns": isr.overruns, "lost": isr.lost,
                           "worst_us": isr.worst_ns / 1000}
                for isr in self.timers
            },
        }
