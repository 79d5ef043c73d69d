"""The recorder: a python-can Listener that keeps frames as they come and sends them to a
Rerun recording in blocks: grouped per message and decoded in bulk as log files are
(``bench.decode.bulk``), their wire bits counted in bulk (``bench.bus.wire_bulk``), logged
column-wise with ``send_columns``: one call per signal per block instead of one ``log`` per
sample.

Blocks go out when ``flush`` is called (a session calls it twice a second of wall time) and
each is flushed to the sink, so a killed run leaves a file readable up to the last block.
Bus statistics per line are kept in 100 ms buckets of bus time and sent when complete.
"""

from __future__ import annotations

import threading
from collections import defaultdict, deque
from typing import Any

import can
import numpy as np
import rerun as rr

from bench.bus.wire import INTERMISSION_BITS, frame_bits
from bench.bus.wire_bulk import frame_bits_bulk
from bench.decode.bulk import DecodedFrames, FrameArrays, decode_arrays
from bench.record.layout import EVENTS, TIMELINE, signal_path, stats_path

BUCKET_S = 0.1
BITRATE = 1_000_000


class BusRecorder(can.Listener):
    def __init__(self, rec: rr.RecordingStream, dbs: dict[str, Any],
                 line_of: dict[Any, str] | None = None) -> None:
        self.rec = rec
        self.dbs = dbs
        self.line_of = line_of or {}
        self.known = {line: {(m.frame_id << 1) | m.is_extended_frame for m in db.messages}
                      for line, db in dbs.items()}  # ID keys, as FrameArrays has them
        self._lock = threading.Lock()
        self._pending: deque[can.Message] = deque()  # appended by the Notifier's thread
        # per line: bucket -> [bits, frames, error frames], kept until the bucket is complete
        self._buckets: dict[str, dict[int, np.ndarray]] = defaultdict(dict)
        self.frames_seen: dict[str, int] = defaultdict(int)  # per message name
        self.samples_sent = 0
        self.unknown = 0  # frames of no known line or message
        self.malformed = 0  # known messages with another length than the DBC's

    def on_message_received(self, msg: can.Message) -> None:
        self._pending.append(msg)  # deque.append is atomic; the work happens in flush

    def line(self, channel: Any) -> str | None:
        if channel in self.line_of:
            return self.line_of[channel]
        if channel in self.dbs:
            return str(channel)
        return next(iter(self.dbs)) if len(self.dbs) == 1 else None

    def flush(self, final: bool = False) -> None:
        """Decode and send what came since the last flush; complete statistics buckets (all
        of them if ``final``)."""
        with self._lock:
            queue = self._pending
            pending = [queue.popleft() for _ in range(len(queue))]  # what is there now
            by_line: dict[str, list[can.Message]] = defaultdict(list)
            for msg in pending:
                line = self.line(msg.channel)
                if line is None:
                    self.unknown += 1
                else:
                    by_line[line].append(msg)
            for line, messages in by_line.items():
                self._record_line(line, messages)
            for line in self.dbs:
                self._send_stats(line, final)
        self.rec.flush()

    def _record_line(self, line: str, messages: list[can.Message]) -> None:
        errors = np.array([m.timestamp for m in messages if m.is_error_frame])
        frames = [m for m in messages if not m.is_error_frame]
        arrays = FrameArrays.of(frames)
        decoded, rejected = decode_arrays(self.dbs[line], arrays)
        bits = np.zeros(len(frames), dtype=np.int64)
        for name, block in decoded.items():
            assert block.index is not None
            spec = self.dbs[line].get_message_by_name(name)
            bits[block.index] = frame_bits_bulk(spec.frame_id, spec.is_extended_frame,
                                                spec.length, arrays.payloads[block.index])
            self._send_message(line, name, block)
        for i in np.flatnonzero(rejected):  # unknown IDs, other lengths: rare, one at a time
            bits[i] = frame_bits(frames[i])
            if int(arrays.keys[i]) in self.known[line]:
                self.malformed += 1
            else:
                self.unknown += 1
        self._count(line, arrays.stamps, bits + INTERMISSION_BITS, errors)

    def _send_message(self, line: str, name: str, decoded: DecodedFrames) -> None:
        self.frames_seen[name] += len(decoded.timestamps)
        for signal, values in decoded.signals.items():
            present = decoded.present[signal]
            if not present.any():
                continue
            column = np.asarray(values[present], dtype=np.float64)
            self.rec.send_columns(
                signal_path(line, name, signal),
                indexes=[rr.TimeColumn(TIMELINE, duration=decoded.timestamps[present])],
                columns=rr.Scalars.columns(scalars=column))
            self.samples_sent += len(column)

    def _count(self, line: str, stamps: np.ndarray, bits: np.ndarray,
               errors: np.ndarray) -> None:
        buckets = self._buckets[line]
        for times, weights, column in ((stamps, bits, 0), (stamps, None, 1), (errors, None, 2)):
            if not len(times):
                continue
            index = (times / BUCKET_S).astype(np.int64)
            first = int(index.min())
            sums = np.bincount(index - first, weights=weights)
            for offset in np.flatnonzero(sums):
                bucket = buckets.setdefault(first + int(offset), np.zeros(3))
                bucket[column] += sums[offset]

    def _send_stats(self, line: str, final: bool) -> None:
        buckets = self._buckets[line]
        if not buckets:
            return
        last = max(buckets)
        complete = sorted(b for b in buckets if final or b < last)
        if not complete:
            return
        counts = np.array([buckets.pop(b) for b in complete])
        ends = (np.array(complete) + 1) * BUCKET_S
        for what, column in (("load_percent", 100 * counts[:, 0] / BITRATE / BUCKET_S),
                             ("frames_per_s", counts[:, 1] / BUCKET_S),
                             ("error_frames", counts[:, 2])):
            self.rec.send_columns(stats_path(line, what),
                                  indexes=[rr.TimeColumn(TIMELINE, duration=ends)],
                                  columns=rr.Scalars.columns(scalars=column))

    def event(self, bus_time_s: float, text: str, level: str = "INFO") -> None:
        self.rec.set_time(TIMELINE, duration=bus_time_s)
        self.rec.log(EVENTS, rr.TextLog(text, level=level))
