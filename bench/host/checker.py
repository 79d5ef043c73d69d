"""The frame-content checker: holds every frame of a line to its DBC.

Checks, each counted per message with the first few examples (bus time, raw bytes): ``unknown``
identifier; ``dlc`` other than defined; ``decode`` failure (strict: a multiplexer value with no
signals); ``range`` (a signal outside its DBC minimum/maximum); ``counter`` (the alive counter
not advancing by exactly 1 modulo 16); ``crc`` (a wrong checksum); ``period`` (the gap to the
previous frame of the message off its GenMsgCycleTime by more than the tolerance).

Frames are checked as arrays, a message at a time (bulk decoding, :mod:`bench.decode.bulk`):
a log's frames at once (:meth:`FrameChecker.check`), a live bus's in batches (it is a python-can
Listener; what it heard is checked when its report is read, or every BATCH frames). The counts
and examples are those of checking frame by frame in bus order, and state (the last time and
counter of each message) carries from one batch to the next.
"""

from __future__ import annotations

from collections import Counter, defaultdict
from dataclasses import dataclass, field
from typing import Any

import can
import numpy as np
from cantools.database.errors import DecodeError

from bench.contract.e2e import ALIVE, CRC8_TABLE, checksum_byte
from bench.decode.bulk import decode_message, valid_multiplexing
from bench.decode.line_frames import LineFrames

EXAMPLES = 3
BATCH = 4096  # frames heard live before they are checked (else when the report is read)
CRC_TABLE = np.array(CRC8_TABLE, dtype=np.uint8)


@dataclass
class Violation:
    kind: str
    message: str
    timestamp: float
    data: bytes
    detail: str


@dataclass
class CheckReport:
    counts: dict[str, Counter[str]] = field(default_factory=lambda: defaultdict(Counter))
    examples: list[Violation] = field(default_factory=list)
    frames: int = 0

    @property
    def passed(self) -> bool:
        return not any(self.counts.values())

    def total(self, kind: str) -> int:
        return sum(per_kind[kind] for per_kind in self.counts.values())


class FrameChecker(can.Listener):
    def __init__(self, db: Any, period_tolerance: float = 0.2) -> None:
        self.db = db
        self.tolerance = period_tolerance
        self._report = CheckReport()
        self._last_time: dict[int, float] = {}
        self._last_counter: dict[int, int] = {}
        self._by_key = {(m.frame_id << 1) | m.is_extended_frame: m for m in db.messages}
        self._heard: list[can.Message] = []
        self._shown: Counter[tuple[str, str]] = Counter()  # examples kept per message and kind

    def on_message_received(self, msg: can.Message) -> None:
        self._heard.append(msg)
        if len(self._heard) >= BATCH:
            self._check_heard()

    @property
    def report(self) -> CheckReport:
        """What was checked, every frame heard so far included."""
        self._check_heard()
        return self._report

    def _check_heard(self) -> None:
        if self._heard:
            heard, self._heard = self._heard, []
            self.check(LineFrames.of_messages(heard))

    def check(self, line: LineFrames) -> None:
        """Check the data frames of ``line`` (after those checked before, in bus order; error
        and remote frames are not held to the DBC)."""
        frames = line.take(~(line.error | line.remote))
        self._report.frames += len(frames)
        found: list[tuple[int, Violation]] = []  # frame, example: a frame's in check order
        keys, groups = np.unique(frames.keys, return_inverse=True)
        for group, key in enumerate(keys.tolist()):
            rows = np.flatnonzero(groups == group)
            spec = self._by_key.get(key)
            if spec is None:
                self._count(found, "unknown", f"0x{key >> 1:X}", frames, rows,
                            lambda row: "not in the DBC")
            else:
                self._check_message(found, spec, key, frames, rows)
        found.sort(key=lambda item: item[0])  # bus order (stable: a frame's checks in order)
        for _, example in found:
            if self._shown[example.message, example.kind] < EXAMPLES:
                self._shown[example.message, example.kind] += 1
                self._report.examples.append(example)

    def _check_message(self, found: list[tuple[int, Violation]], spec: Any, key: int,
                       frames: LineFrames, rows: np.ndarray) -> None:
        name = spec.name
        self._check_periods(found, spec, key, frames, rows)
        wrong = frames.lengths[rows] != spec.length
        self._count(found, "dlc", name, frames, rows[wrong], lambda row: (
            f"DLC {frames.lengths[row]}, DBC says {spec.length}"))
        rows = rows[~wrong]
        valid = valid_multiplexing(spec, frames.payloads[rows])
        self._count(found, "decode", name, frames, rows[~valid],
                    lambda row: decode_error(spec, frames, row))
        rows = rows[valid]
        decoded = decode_message(spec, frames.stamps[rows],
                                 np.ascontiguousarray(frames.payloads[rows]))
        self._check_ranges(found, spec, frames, rows, decoded.signals, decoded.present)
        if ALIVE in decoded.signals:
            counters = decoded.signals[ALIVE].astype(np.int64)
            last = self._last_counter.get(key)
            before = np.concatenate(([-1 if last is None else last], counters[:-1]))
            skipped = (before >= 0) & (counters != (before + 1) % 16)
            self._count(found, "counter", name, frames, rows[skipped], lambda row: (
                f"alive counter {before[np.searchsorted(rows, row)]} -> "
                f"{counters[np.searchsorted(rows, row)]}"))
            if len(counters):
                self._last_counter[key] = int(counters[-1])
        index = checksum_byte(spec)
        if index is not None and len(rows):
            bad = frames.payloads[rows, index] != checksums(key >> 1, frames.payloads[rows],
                                                            index, spec.length)
            self._count(found, "crc", name, frames, rows[bad],
                        lambda row: "checksum does not match")

    def _check_periods(self, found: list[tuple[int, Violation]], spec: Any, key: int,
                       frames: LineFrames, rows: np.ndarray) -> None:
        if not len(rows):
            return
        stamps = frames.stamps[rows]
        last = self._last_time.get(key)
        self._last_time[key] = float(stamps[-1])
        if not spec.cycle_time:
            return
        before = np.concatenate(([np.nan if last is None else last], stamps[:-1]))
        period = spec.cycle_time / 1000
        gaps = stamps - before
        off = np.abs(gaps - period) > self.tolerance * period  # (NaN: the first, not judged)
        self._count(found, "period", spec.name, frames, rows[off], lambda row: (
            f"{gaps[np.searchsorted(rows, row)] * 1000:.3f} ms since the last, cycle time "
            f"{spec.cycle_time} ms"))

    def _check_ranges(self, found: list[tuple[int, Violation]], spec: Any,
                      frames: LineFrames, rows: np.ndarray, values: dict[str, np.ndarray],
                      present: dict[str, np.ndarray]) -> None:
        """Each signal outside its DBC minimum/maximum, in the DBC's order within a frame."""
        for signal in spec.signals:
            low, high = signal.minimum, signal.maximum
            if low is None and high is None:
                continue
            column = values[signal.name]
            outside = np.zeros(len(rows), dtype=bool)
            if low is not None:
                outside |= column < low
            if high is not None:
                outside |= column > high
            outside &= present[signal.name]
            self._count(found, "range", spec.name, frames, rows[outside],
                        lambda row, column=column, signal=signal: (
                            f"{signal.name} = {column[np.searchsorted(rows, row)].item()} "
                            f"outside {signal.minimum}..{signal.maximum}"))

    def _count(self, found: list[tuple[int, Violation]], kind: str, name: str,
               frames: LineFrames, rows: np.ndarray, detail: Any) -> None:
        """``rows`` violate ``kind``: counted, and their first EXAMPLES offered as examples
        (:meth:`check` keeps the first EXAMPLES of each message and kind in bus order: the
        range violations of several signals share one count)."""
        if not len(rows):
            return
        self._report.counts[name][kind] += len(rows)
        for row in rows[:EXAMPLES].tolist():
            data = bytes(frames.payloads[row, :frames.lengths[row]])
            found.append((row, Violation(kind, name, float(frames.stamps[row]), data,
                                         detail(row))))


def checksums(can_id: int, payloads: np.ndarray, index: int, length: int) -> np.ndarray:
    """CRC-8/SAE-J1850 of each frame (``bench.contract.e2e``), over the ID's low byte and
    every data byte but the checksum's, a column at a time."""
    crc = np.full(len(payloads), 0xFF, dtype=np.uint8)
    crc = CRC_TABLE[crc ^ np.uint8(can_id & 0xFF)]
    for column in range(length):
        if column != index:
            crc = CRC_TABLE[crc ^ payloads[:, column]]
    return crc ^ np.uint8(0xFF)


def decode_error(spec: Any, frames: LineFrames, row: int) -> str:
    """cantools' own words for a frame it will not decode (an example's detail)."""
    data = bytes(frames.payloads[row, :frames.lengths[row]])
    try:
        spec.decode(data)
    except (DecodeError, ValueError) as exc:
        return str(exc)
    return "not decodable"
