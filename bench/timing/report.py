"""The timing report of a run, as JSON with stable field names: what CI compares against a
baseline and what ``hil-bench timing`` computes from any log.

Per line: bus load, frame and error-frame counts, and per cyclic message its count, its
period statistics against GenMsgCycleTime (mean, min, max, p99 of the deviation) and, when the
kernel's statistics are at hand, the observed worst response time next to the static bound.
Named latency chains (a frame to the next frame of another message). Per board, when the
boards' reports are at hand: CPU load and overruns. A log alone gives everything but the
response times and the boards (a log has no queueing times and no CPU).
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Mapping, Sequence
from typing import Any, NotRequired, TypedDict

import numpy as np

from bench.bus.reports import LineReport
from bench.bus.wire import INTERMISSION_BITS
from bench.bus.wire_bulk import columns_bits
from bench.decode.line_frames import LineFrames

SCHEMA = "hil-bench/timing-report/1"
Chain = tuple[str, str, str, str]  # (line of the cause, message, line of the effect, message)


class MessageEntry(TypedDict):
    """One message of a line: the period figures when it is cyclic and was seen three times,
    the response times when the kernel's statistics and the static bounds are at hand."""

    id: str  # "0x1a0"
    count: int
    cycle_ms: float | None  # GenMsgCycleTime (None: not cyclic)
    period_mean_ms: NotRequired[float]
    period_min_ms: NotRequired[float]
    period_max_ms: NotRequired[float]
    jitter_p99_us: NotRequired[float]
    worst_response_us: NotRequired[float]
    wcrt_bound_us: NotRequired[float]


class LineEntry(TypedDict):
    bitrate: int
    load_percent: float
    frames: int
    error_frames: int
    messages: dict[str, MessageEntry]


class ChainEntry(TypedDict):
    count: int
    p50_ms: NotRequired[float]
    p99_ms: NotRequired[float]
    max_ms: NotRequired[float]


class BoardEntry(TypedDict, total=False):
    cpu_load_percent: float
    overruns: int
    lost_interrupts: int
    crashed: bool  # alone: a board crashed by a fault, which wrote no report


class TimingReport(TypedDict):
    schema: str
    window_s: list[float]  # [start, end) in bus time
    lines: dict[str, LineEntry]
    chains: dict[str, ChainEntry]
    boards: NotRequired[dict[str, BoardEntry]]
    system: NotRequired[str]  # a system's run (hil-bench up): its name
    serial: NotRequired[dict[str, dict[str, int]]]  # KNEE: its GUI link's frames and bytes


# The fields a report's entries may have: what a system file's [[limit]] may name.
MESSAGE_FIELDS = tuple(key for key in MessageEntry.__annotations__ if key != "id")
LINE_FIELDS = tuple(key for key in LineEntry.__annotations__ if key != "messages")
BOARD_FIELDS = tuple(key for key in BoardEntry.__annotations__ if key != "crashed")


def _stats(values: np.ndarray, digits: int = 3) -> dict[str, float]:
    return {"p50": round(float(np.percentile(values, 50)), digits),
            "p99": round(float(np.percentile(values, 99)), digits),
            "max": round(float(values.max()), digits)}


def period_stats(times_s: np.ndarray, cycle_ms: float) -> dict[str, float]:
    """A cyclic message's periods against its GenMsgCycleTime: mean, min, max (ms) and the
    p99 of the deviation (us). One definition for the report and the monitor."""
    periods = np.diff(times_s) * 1e3
    deviation = np.abs(periods - cycle_ms) * 1e3
    return {"period_mean_ms": round(float(periods.mean()), 6),
            "period_min_ms": round(float(periods.min()), 6),
            "period_max_ms": round(float(periods.max()), 6),
            "jitter_p99_us": round(float(np.percentile(deviation, 99)), 3)}


def line_report(frames: LineFrames, db: Any, bitrate: int, start_s: float,
                end_s: float, kernel_line: LineReport | None = None,
                bounds_us: Mapping[int, float] | None = None) -> LineEntry:
    window = frames.within(start_s, end_s)
    carried = window.take(~window.error)
    bits = columns_bits(carried.can_ids, carried.extended, carried.remote, carried.dlc,
                        carried.lengths, carried.payloads) + INTERMISSION_BITS * len(carried)
    out: LineEntry = {
        "bitrate": bitrate,  # what the load is of (hil-bench timing takes it from a report)
        "load_percent": round(100 * bits / bitrate / (end_s - start_s), 3),
        "frames": len(carried),
        "error_frames": int(window.error.sum()),
        "messages": {},
    }
    responses = {} if kernel_line is None else kernel_line["max_response_us"]
    for spec in sorted(db.messages, key=lambda s: s.frame_id):
        times = carried.stamps[carried.can_ids == spec.frame_id]
        entry: MessageEntry = {"id": hex(spec.frame_id), "count": len(times),
                               "cycle_ms": spec.cycle_time}
        if spec.cycle_time and len(times) > 2:
            entry.update(period_stats(times, spec.cycle_time))  # type: ignore[typeddict-item]
        if hex(spec.frame_id) in responses:
            entry["worst_response_us"] = round(float(responses[hex(spec.frame_id)]), 3)
        if bounds_us and spec.frame_id in bounds_us:
            entry["wcrt_bound_us"] = round(float(bounds_us[spec.frame_id]), 3)
        out["messages"][spec.name] = entry
    return out


def chain_report(decoded_stamps: Mapping[tuple[str, str], np.ndarray], chains: Sequence[Chain],
                 start_s: float, end_s: float = math.inf) -> dict[str, ChainEntry]:
    """Each chain's latency: from every frame of the cause to the next frame of the effect,
    both in the report's window (as the lines' figures are)."""
    out: dict[str, ChainEntry] = {}
    for cause_line, cause, effect_line, effect in chains:
        first = decoded_stamps.get((cause_line, cause), np.array([]))
        second = decoded_stamps.get((effect_line, effect), np.array([]))
        first = first[(first >= start_s) & (first < end_s)]
        second = second[second < end_s]
        after = np.searchsorted(second, first)
        ok = after < len(second)
        if not ok.any():
            out[f"{cause}->{effect}"] = {"count": 0}
            continue
        latency = (second[after[ok]] - first[ok]) * 1e3
        stats = _stats(latency, 6)
        out[f"{cause}->{effect}"] = {"count": int(ok.sum()), "p50_ms": stats["p50"],
                                     "p99_ms": stats["p99"], "max_ms": stats["max"]}
    return out


def board_cpu(report: Mapping[str, Any]) -> dict[str, Any]:
    """A board's CPU figures; a board crashed by a fault wrote none: NaN for any ISR."""
    cpu: dict[str, Any] | None = report.get("cpu")
    if cpu is not None:
        return cpu
    return {"load": math.nan, "isrs": defaultdict(lambda: {"overruns": math.nan,
                                                           "lost": math.nan})}


def board_report(boards: Mapping[str, Any]) -> dict[str, BoardEntry]:
    out: dict[str, BoardEntry] = {}
    for name, report in sorted(boards.items()):
        if "cpu" not in report:  # a board crashed by a fault wrote no report
            out[name] = {"crashed": True}
            continue
        isrs = report["cpu"]["isrs"]
        out[name] = {"cpu_load_percent": round(100 * report["cpu"]["load"], 3),
                     "overruns": sum(isr["overruns"] for isr in isrs.values()),
                     "lost_interrupts": sum(isr["lost"] for isr in isrs.values())}
    return out


def message_stamps(frames: Mapping[str, LineFrames],
                   dbs: Mapping[str, Any]) -> dict[tuple[str, str], np.ndarray]:
    out: dict[tuple[str, str], np.ndarray] = {}
    for line, db in dbs.items():  # (a line without a DBC has no messages to stamp)
        line_frames = frames.get(line, LineFrames.empty())
        carried = line_frames.take(~line_frames.error)
        for spec in db.messages:
            times = carried.stamps[carried.can_ids == spec.frame_id]
            if len(times):
                out[(line, spec.name)] = times
    return out


def timing_report(frames: Mapping[str, LineFrames], dbs: Mapping[str, Any],
                  bitrate: int | Mapping[str, int], start_s: float, end_s: float,
                  chains: Sequence[Chain] = (),
                  kernel_lines: Mapping[str, LineReport] | None = None,
                  bounds_us: Mapping[str, Mapping[int, float]] | None = None,
                  boards: Mapping[str, Any] | None = None) -> TimingReport:
    """The whole report: every line of ``dbs`` (its frames in ``frames``; ``bitrate`` one for
    all lines or one per line), the chains, and
    what only a run knows when given (the kernel's per-line statistics, the static bounds,
    the boards). A scenario and ``hil-bench timing LOG`` build it here, the same way."""
    report: TimingReport = {
        "schema": SCHEMA, "window_s": [start_s, end_s],
        "lines": {line: line_report(frames.get(line, LineFrames.empty()), dbs[line],
                                    bitrate if isinstance(bitrate, int) else bitrate[line],
                                    start_s, end_s, (kernel_lines or {}).get(line),
                                    (bounds_us or {}).get(line))
                  for line in sorted(dbs)},
        "chains": chain_report(message_stamps(frames, dbs), chains, start_s, end_s),
    }
    if boards is not None:
        report["boards"] = board_report(boards)
    return report
