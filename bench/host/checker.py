"""The frame-content checker: a python-can Listener that holds every frame of a line to its DBC.

Checks, each counted per message with the first few examples (bus time, raw bytes): ``unknown``
identifier; ``dlc`` other than defined; ``decode`` failure (strict); ``range`` (a signal outside
its DBC minimum/maximum); ``counter`` (the alive counter not advancing by exactly 1 modulo 16);
``crc`` (a wrong checksum); ``period`` (the gap to the previous frame of the message off its
GenMsgCycleTime by more than the tolerance); ``sender`` (sent by a node the DBC does not list,
when ``sender_of`` can tell who sent it). Usable live (on a Notifier) and on a log.
"""

from __future__ import annotations

from collections import Counter, defaultdict
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import can
from cantools.database.errors import DecodeError

from bench.contract.e2e import ALIVE, valid_checksum

EXAMPLES = 3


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
    def __init__(self, db: Any, period_tolerance: float = 0.2,
                 sender_of: Callable[[can.Message], str | None] | None = None) -> None:
        self.db = db
        self.tolerance = period_tolerance
        self.sender_of = sender_of
        self.report = CheckReport()
        self._last_time: dict[int, float] = {}
        self._last_counter: dict[int, int] = {}
        self._by_id = {(m.frame_id, m.is_extended_frame): m for m in db.messages}

    def _violation(self, kind: str, name: str, msg: can.Message, detail: str) -> None:
        self.report.counts[name][kind] += 1
        if self.report.counts[name][kind] <= EXAMPLES:
            self.report.examples.append(
                Violation(kind, name, msg.timestamp, bytes(msg.data), detail))

    def on_message_received(self, msg: can.Message) -> None:
        if msg.is_error_frame or msg.is_remote_frame:
            return
        self.report.frames += 1
        spec = self._by_id.get((msg.arbitration_id, msg.is_extended_id))
        if spec is None:
            self._violation("unknown", f"0x{msg.arbitration_id:X}", msg, "not in the DBC")
            return
        name, data = spec.name, bytes(msg.data)
        self._check_period(spec, msg)
        if self.sender_of is not None:
            sender = self.sender_of(msg)
            if sender is not None and spec.senders and sender not in spec.senders:
                self._violation("sender", name, msg, f"sent by {sender}, DBC says "
                                f"{', '.join(spec.senders)}")
        if len(data) != spec.length:
            self._violation("dlc", name, msg, f"DLC {len(data)}, DBC says {spec.length}")
            return
        try:
            values = spec.decode(data, decode_choices=False, scaling=True,
                                 allow_truncated=False, allow_excess=False)
        except (DecodeError, ValueError) as exc:
            self._violation("decode", name, msg, str(exc))
            return
        for signal in spec.signals:
            value = values.get(signal.name)
            low, high = signal.minimum, signal.maximum
            if value is not None and ((low is not None and value < low)
                                      or (high is not None and value > high)):
                self._violation("range", name, msg, f"{signal.name} = {value} outside "
                                f"{low}..{high}")
        if ALIVE in values:
            counter = int(values[ALIVE])
            last = self._last_counter.get(spec.frame_id)
            if last is not None and counter != (last + 1) % 16:
                self._violation("counter", name, msg, f"alive counter {last} -> {counter}")
            self._last_counter[spec.frame_id] = counter
        if not valid_checksum(spec, data):
            self._violation("crc", name, msg, "checksum does not match")

    def _check_period(self, spec: Any, msg: can.Message) -> None:
        last = self._last_time.get(spec.frame_id)
        self._last_time[spec.frame_id] = msg.timestamp
        if last is None or not spec.cycle_time:
            return
        period = spec.cycle_time / 1000
        gap = msg.timestamp - last
        if abs(gap - period) > self.tolerance * period:
            self._violation("period", spec.name, msg,
                            f"{gap * 1000:.3f} ms since the last, cycle time {spec.cycle_time} ms")
