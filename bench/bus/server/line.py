"""One CAN line: pending frames, bitwise arbitration and the wire occupancy they cause.

The line is a pure, clock-free state machine driven by the kernel: ``submit`` frames with a
release time, ask ``next_event`` when something can happen, then at that instant call
``complete`` (the frame on the wire reached its EOF) and, once every participant due at the
instant has spoken, ``arbitrate`` (the line is idle: the pending frame with the lowest
arbitration key starts its SOF). Ties between identical keys, which a real bus would turn into
a collision, go to the sender whose name sorts first, then to the earlier submission. The
frames that lose at a SOF wait for the next, but a one-shot sender's (its port's
``one_shot``, FILTER_ONE_SHOT) leave the line into ``lost``, which the kernel's delivery
confirms to them as aborted.

Every frame of a run passes through its line several times, so the line and its frames are C
(``bench/bus/server/_line.c``, the one implementation; its comment says how the heaps and the
statistics work): a :class:`Frame` computes its arbitration key and its bit count once, in C,
and the line keeps its traffic statistics as frames complete. What is here is the report.

Bus load counts a frame's bits plus its 3-bit intermission as occupied time, so a saturated
line reads 100 %; peaks over grid-aligned 100 ms and 1 s windows are exact to the nanosecond.
"""

from __future__ import annotations

from bench.bus.reports import LineReport
from bench.bus.server import _core
from bench.bus.server._core import Frame, Line

__all__ = ["WINDOWS_NS", "CanLine", "Frame"]

WINDOWS_NS: dict[str, int] = dict(_core.WINDOWS_NS)
"""The windows whose peak load each line keeps as it goes, by name (the C line's)."""


class CanLine(Line):
    """A named CAN line at a fixed bitrate (see the module docstring for the protocol)."""

    __slots__ = ()

    def report(self, elapsed_ns: int, held: int = 0) -> LineReport:
        """``held``: frames of bus-off nodes kept back from this line. Every frame accepted
        was transmitted, or is still queued, on the wire, or held at the end: none vanishes."""
        on_wire = int(self.current is not None)  # (one to be destroyed is retried)
        load = self.occupied_until(elapsed_ns) / elapsed_ns if elapsed_ns else 0.0
        return {
            "bitrate": self.bitrate, "pending": self.pending, "accepted": self.accepted,
            "queued_at_end": self.pending + on_wire + held,
            "frames": self.frames,
            "error_frames": self.error_frames,
            "bits": self.bits,
            "load": load,
            "peak_load": {name: self.peak_window_load(ns, elapsed_ns)
                          for name, ns in WINDOWS_NS.items()},
            "per_sender": dict(sorted(self.per_sender.items())),
            "max_queue_delay_us": {
                f"0x{k:X}": v / 1000 for k, v in sorted(self.max_queue_delay_ns.items())
            },
            "max_response_us": {
                f"0x{k:X}": v / 1000 for k, v in sorted(self.max_response_ns.items())
            },
        }
