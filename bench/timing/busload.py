"""Static bus load and worst-case response times of the cyclic messages of one DBC file.

A message's period is its ``GenMsgCycleTime``; messages without one (event-driven) cannot be
bounded without a minimum inter-arrival time and are listed apart, but still count as
blocking for the messages above them. Jitter can be given per message name; the deadline is
the period.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from bench.contract.dbc import load_dbc
from bench.errors import ConfigError
from bench.timing.response_time import MessageTiming, ResponseTime, analyse, line_load

NS_PER_MS = 1_000_000


@dataclass
class BusLoad:
    dbc: Path
    bitrate: int
    results: list[ResponseTime]
    event_messages: list[str]

    @property
    def load(self) -> float:
        return line_load(self.results)

    @property
    def misses(self) -> list[ResponseTime]:
        return [r for r in self.results if r.misses_deadline]


def bus_load(path: Path, bitrate: int = 1_000_000,
             jitter_us: dict[str, float] | None = None, check_jitter: bool = True) -> BusLoad:
    """The analysis of ``path``'s cyclic messages at ``bitrate`` (see module docstring);
    ``check_jitter``: a jitter for a message ``path`` does not define is an error."""
    db = load_dbc(path)
    jitter_us = dict(jitter_us or {})
    names = {m.name for m in db.messages}
    unknown = sorted(set(jitter_us) - names)
    if unknown and check_jitter:
        raise ConfigError(f"--jitter for unknown messages: {', '.join(unknown)}")
    timings: list[MessageTiming] = []
    events: list[MessageTiming] = []
    for msg in db.messages:
        timing = MessageTiming(
            msg.name, msg.frame_id, msg.length, int((msg.cycle_time or 0) * NS_PER_MS),
            msg.is_extended_frame, round(jitter_us.get(msg.name, 0.0) * 1000),
        )
        (timings if msg.cycle_time else events).append(timing)
    results = analyse(timings, bitrate, sporadic=events)
    return BusLoad(path, bitrate, results, sorted(e.name for e in events))
