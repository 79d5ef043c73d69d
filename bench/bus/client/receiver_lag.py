"""What a timed participant measures of its frames in real time: how late, on the wall clock,
it reads each frame against when it was due to, per line — the figure a receiver's firmware
lives with, and the one the verdict judges (the kernel's own figure stops where it hands the
frame on, before the socket and the receiver's scheduling). A frame is due at its end on the
bus, or, for one handed over with a wake (a board's mailbox read at its next interrupt), at the
wake's bus time: waiting in the mailbox for the firmware is the model's, not lag.

Bus time 0 sits at the kernel's monotonic ``t0`` (one query, at the first wake: bus time has
started by then); CLOCK_MONOTONIC is the same clock in every process of the machine. At the end
of the run the participant sends what it measured to the kernel (``LAG_REPORT``), which puts it
in its report as ``receiver_lag_us``.
"""

from __future__ import annotations

import contextlib

from bench.bus import protocol as p
from bench.bus.client.link import Link
from bench.bus.lag import LagHistogram, step_histogram
from bench.errors import BenchError
from bench.units import NS_PER_S


class ReceiverLag:
    def __init__(self, link: Link) -> None:
        self.link = link
        self.t0: float | None = None
        self.per_line: dict[int, LagHistogram] = {}

    def start(self) -> None:
        """Where bus time 0 is on the wall clock (called at the first wake)."""
        origin = self.link.query("clock")
        if origin.get("started"):
            self.t0 = float(origin["t0_monotonic"])

    def add(self, body: memoryview, read_at: float, due_ns: int = 0) -> None:
        """The CAN frames of one packet, read at monotonic ``read_at``, due at their ends or
        at ``due_ns`` (a wake's bus time) if later (not the sender's own confirmations, the
        signals or the serial bytes)."""
        if self.t0 is None:
            return
        now = read_at - self.t0
        for line, time_ns, _, flags, _, _ in p.iter_records(body):
            if line >= p.SERIAL_BASE or flags & p.FLAG_OWN:
                continue
            histogram = self.per_line.get(line)
            if histogram is None:
                histogram = self.per_line[line] = step_histogram()
            histogram.add(now - max(time_ns, due_ns) / NS_PER_S)

    def send_report(self, skipped_periods: int) -> None:
        """Hand the kernel what was measured, if nothing, with the timer periods the
        participant came too late for (the run has ended; the kernel, which waits for it, may
        be gone)."""
        lines = {self.link.lines[index].name: hist.summary()
                 for index, hist in sorted(self.per_line.items()) if index in self.link.lines}
        with contextlib.suppress(BenchError):
            self.link.send(p.json_packet(p.LAG_REPORT, {"lines": lines,
                                                        "skipped_periods": skipped_periods}))
