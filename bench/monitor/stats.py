"""What the monitor shows, computed as frames arrive (a python-can Listener): per message the
count, rate, mean period and jitter against GenMsgCycleTime, the last decoded values and the
frame-content checker's violations; per line the bus load and the error frames.

Jitter is the timing report's own statistic (``bench.timing.report.period_stats``: the p99
of ``|period - GenMsgCycleTime|``), so the monitor and the report of one run agree; the load
counts each frame's exact wire bits plus the intermission, as the kernel does.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import Any

import can
import numpy as np
from cantools.database.errors import DecodeError

from bench.bus.wire import INTERMISSION_BITS, frame_bits
from bench.host.checker import FrameChecker
from bench.timing.report import period_stats


@dataclass
class MessageStats:
    times: list[float] = field(default_factory=list)
    last: dict[str, Any] = field(default_factory=dict)


@dataclass
class LineStats:
    db: Any
    bitrate: int
    checker: FrameChecker
    messages: dict[str, MessageStats] = field(default_factory=dict)
    bits: int = 0
    frames: int = 0
    error_frames: int = 0
    first: float | None = None
    last: float | None = None


class BusMonitor(can.Listener):
    def __init__(self, dbs: dict[str, Any], bitrate: int = 1_000_000,
                 since_s: float = 0.0) -> None:
        """``since_s``: ignore frames before this bus time (a report's window)."""
        self.since_s = since_s
        self.lines = {line: LineStats(db, bitrate, FrameChecker(db)) for line, db in dbs.items()}
        self._by_id = {line: {(m.frame_id, m.is_extended_frame): m for m in db.messages}
                       for line, db in dbs.items()}
        self._lock = threading.Lock()

    def _line(self, channel: Any) -> str | None:
        if str(channel) in self.lines:
            return str(channel)
        return next(iter(self.lines)) if len(self.lines) == 1 else None

    def on_message_received(self, msg: can.Message) -> None:
        line = self._line(msg.channel)
        if line is None or msg.timestamp < self.since_s:
            return
        with self._lock:
            stats = self.lines[line]
            stats.first = msg.timestamp if stats.first is None else stats.first
            stats.last = msg.timestamp
            if msg.is_error_frame:
                stats.error_frames += 1
                return
            stats.frames += 1
            if stats.frames > 1:  # the span runs from the first frame's end: its bits are before
                stats.bits += frame_bits(msg) + INTERMISSION_BITS
            stats.checker.on_message_received(msg)
            spec = self._by_id[line].get((msg.arbitration_id, msg.is_extended_id))
            if spec is None:
                return
            entry = stats.messages.setdefault(spec.name, MessageStats())
            entry.times.append(msg.timestamp)
            try:
                entry.last = dict(spec.decode(bytes(msg.data)))
            except (DecodeError, ValueError, KeyError):
                entry.last = {"(undecodable)": bytes(msg.data).hex()}

    def snapshot(self) -> dict[str, Any]:
        """Everything shown, as plain data (the table's rows; JSON in snapshot mode)."""
        with self._lock:
            out: dict[str, Any] = {}
            for line, stats in self.lines.items():
                span = (stats.last or 0.0) - (stats.first or 0.0)
                violations = {name: dict(kinds) for name, kinds in
                              stats.checker.report.counts.items() if sum(kinds.values())}
                messages = {}
                for spec in sorted(stats.db.messages, key=lambda s: s.frame_id):
                    entry = stats.messages.get(spec.name)
                    if entry is None:
                        continue
                    times = np.array(entry.times)
                    row: dict[str, Any] = {"count": len(times), "cycle_ms": spec.cycle_time,
                                           "last": entry.last,
                                           "violations": violations.get(spec.name, {})}
                    if len(times) > 1:
                        row["rate_hz"] = (len(times) - 1) / (times[-1] - times[0])
                        row["period_mean_ms"] = float(np.diff(times).mean() * 1e3)
                        if spec.cycle_time:
                            cyclic = period_stats(times, spec.cycle_time)
                            row["jitter_p99_us"] = cyclic["jitter_p99_us"]
                    messages[spec.name] = row
                out[line] = {
                    "frames": stats.frames, "error_frames": stats.error_frames,
                    "load_percent": 100 * stats.bits / stats.bitrate / span if span > 0 else 0.0,
                    "span_s": span, "messages": messages,
                    "unknown": {k: v for k, v in violations.items() if k.startswith("0x")},
                }
            return out
