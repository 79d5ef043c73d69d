"""The recorder: a python-can Listener that buffers frames per message and sends them to a
Rerun recording in blocks, decoded in bulk (``bench.decode.bulk``) and logged column-wise with
``send_columns``: one call per signal per block instead of one ``log`` per sample.

Blocks go out when ``flush`` is called (a session calls it twice a second of wall time) and
each is flushed to the sink, so a killed run leaves a file readable up to the last block.
Bus statistics per line are kept in 100 ms buckets of bus time and sent when complete.
"""

from __future__ import annotations

import threading
from collections import defaultdict
from typing import Any

import can
import numpy as np
import rerun as rr

from bench.bus.wire import INTERMISSION_BITS, frame_bits
from bench.decode.bulk import decode_message
from bench.record.layout import EVENTS, TIMELINE, signal_path, stats_path

BUCKET_S = 0.1


class BusRecorder(can.Listener):
    def __init__(self, rec: rr.RecordingStream, dbs: dict[str, Any],
                 line_of: dict[Any, str] | None = None) -> None:
        self.rec = rec
        self.dbs = dbs
        self.line_of = line_of or {}
        self.specs = {line: {(m.frame_id, m.is_extended_frame): m for m in db.messages}
                      for line, db in dbs.items()}
        self._lock = threading.Lock()
        self._frames: dict[tuple[str, int, bool], tuple[list[float], list[bytes]]] = (
            defaultdict(lambda: ([], [])))
        self._buckets: dict[str, dict[int, list[int]]] = defaultdict(
            lambda: defaultdict(lambda: [0, 0, 0]))  # bucket -> bits, frames, error frames
        self.frames_seen: dict[str, int] = defaultdict(int)  # per message name
        self.samples_sent = 0
        self.unknown = 0  # frames of no known line or message
        self.malformed = 0  # known messages with another length than the DBC's

    def line(self, msg: can.Message) -> str | None:
        channel = msg.channel
        if channel in self.line_of:
            return self.line_of[channel]
        if channel in self.dbs:
            return str(channel)
        return next(iter(self.dbs)) if len(self.dbs) == 1 else None

    def on_message_received(self, msg: can.Message) -> None:
        line = self.line(msg)
        if line is None:
            self.unknown += 1
            return
        bucket = int(msg.timestamp / BUCKET_S)
        with self._lock:
            counts = self._buckets[line][bucket]
            if msg.is_error_frame:
                counts[2] += 1
                return
            counts[0] += frame_bits(msg) + INTERMISSION_BITS
            counts[1] += 1
            times, payloads = self._frames[(line, msg.arbitration_id, msg.is_extended_id)]
            times.append(msg.timestamp)
            # a frame whose length is not the DBC's is kept out of the series (counted)
            payloads.append(bytes(msg.data).ljust(8, b"\0")[:8] + bytes((msg.dlc,)))

    def flush(self, final: bool = False) -> None:
        """Decode and send what was buffered; complete statistics buckets (all if final)."""
        with self._lock:
            frames, self._frames = self._frames, defaultdict(lambda: ([], []))
            buckets: dict[str, dict[int, list[int]]] = {}
            for line, per_bucket in self._buckets.items():
                last = max(per_bucket) if per_bucket else 0
                complete = [b for b in per_bucket if final or b < last]
                buckets[line] = {b: per_bucket.pop(b) for b in sorted(complete)}
        for (line, frame_id, extended), (times, payloads) in frames.items():
            self._send_message(line, frame_id, extended, times, payloads)
        for line, counts in buckets.items():
            self._send_stats(line, counts)
        self.rec.flush()

    def _send_message(self, line: str, frame_id: int, extended: bool, times: list[float],
                      payloads: list[bytes]) -> None:
        spec = self.specs[line].get((frame_id, extended))
        if spec is None:
            self.unknown += len(times)
            return
        rows = np.frombuffer(b"".join(payloads), dtype=np.uint8).reshape(-1, 9)
        keep = rows[:, 8] == spec.length
        self.malformed += int((~keep).sum())
        stamps = np.asarray(times)[keep]
        data = rows[keep, :8]
        self.frames_seen[spec.name] += len(stamps)
        decoded = decode_message(spec, stamps, np.ascontiguousarray(data))
        for name, values in decoded.signals.items():
            present = decoded.present[name]
            if not present.any():
                continue
            column = np.asarray(values[present], dtype=np.float64)
            self.rec.send_columns(
                signal_path(line, spec.name, name),
                indexes=[rr.TimeColumn(TIMELINE, duration=stamps[present])],
                columns=rr.Scalars.columns(scalars=column))
            self.samples_sent += len(column)

    def _send_stats(self, line: str, done: dict[int, list[int]]) -> None:
        if not done:
            return
        ends = (np.array(list(done)) + 1) * BUCKET_S
        counts = np.array(list(done.values()), dtype=np.float64)
        bitrate = 1_000_000
        for what, column in (("load_percent", 100 * counts[:, 0] / bitrate / BUCKET_S),
                             ("frames_per_s", counts[:, 1] / BUCKET_S),
                             ("error_frames", counts[:, 2])):
            self.rec.send_columns(stats_path(line, what),
                                  indexes=[rr.TimeColumn(TIMELINE, duration=ends)],
                                  columns=rr.Scalars.columns(scalars=column))

    def event(self, bus_time_s: float, text: str, level: str = "INFO") -> None:
        self.rec.set_time(TIMELINE, duration=bus_time_s)
        self.rec.log(EVENTS, rr.TextLog(text, level=level))
