"""The timing measurements every PALExo scenario makes from its bus log and board reports:
the master's loop period and jitter, each node's cyclic period against GenMsgCycleTime, the
latency from a sensor frame to the motor command that used it, bus load per line, observed
worst response time per line next to the static bound, master CPU load and overruns, and the
frame-content checker on both lines."""

from __future__ import annotations

from typing import Any

import can

from bench.host.checker import FrameChecker
from bench.scenarios.verdict import Verdict
from bench.timing.busload import bus_load
from bench.timing.report import SCHEMA, board_report, chain_report, line_report, message_stamps
from firmware_emulators.firmware.palexo.network import DBC_FILES, LINES, database

SETTLE_S = 0.2  # boot: heartbeats and the first host command
L, R = LINES["L"], LINES["R"]
CHAINS = (  # angle sensor frame -> master motor command -> motor driver status, per leg
    (L, "Angle_AngleL1", L, "MotorCommand_MotorL1"),
    (L, "MotorCommand_MotorL1", L, "MotorStatus_MotorL1"),
    (L, "Info_InfoL", L, "MotorCommand_MotorL1"),
    (R, "Angle_AngleR1", R, "MotorCommand_MotorR1"),
    (R, "MotorCommand_MotorR1", R, "MotorStatus_MotorR1"),
)


def timing_report(frames: dict[str, list[can.Message]], boards: dict[str, Any],
                  kernel: dict[str, Any], duration_s: float) -> dict[str, Any]:
    """The run's timing report (bench.timing.report), from SETTLE_S to the end."""
    dbs = {line: database(line) for line in LINES.values()}
    lines = {}
    for line in LINES.values():
        bounds = {r.can_id: r.response_ns / 1000 for r in bus_load(DBC_FILES[line]).results
                  if r.response_ns is not None}
        lines[line] = line_report(frames[line], dbs[line], 1_000_000, SETTLE_S, duration_s,
                                  kernel["lines"][line], bounds)
    return {"schema": SCHEMA, "window_s": [SETTLE_S, duration_s], "lines": lines,
            "chains": chain_report(message_stamps(frames, dbs), CHAINS, SETTLE_S),
            "boards": board_report(boards)}


def read_log(path: Any) -> dict[str, list[can.Message]]:
    """The run's BLF per line (channel 0 is the left line, 1 the right: the kernel's order)."""
    names = list(LINES.values())
    per_line: dict[str, list[can.Message]] = {line: [] for line in names}
    with can.LogReader(str(path)) as reader:
        for msg in reader:
            channel = msg.channel
            line = names[channel] if isinstance(channel, int) and channel < len(names) else str(
                channel)
            per_line.setdefault(line, []).append(msg)
    return per_line


def add_timing(verdict: Verdict, frames: dict[str, list[can.Message]],
               report: dict[str, Any], boards: dict[str, Any],
               kernel: dict[str, Any]) -> None:
    """The verdict's timing measurements, read off the run's timing report (one computation
    of every statistic), plus the kernel's whole-run load and the frame-content checker."""
    command = report["lines"][LINES["L"]]["messages"]["MotorCommand_MotorL1"]
    verdict.add("master loop period", command["period_mean_ms"], "ms", 3.999, 4.001)
    verdict.add("master loop jitter (max - min)",
                (command["period_max_ms"] - command["period_min_ms"]) * 1e3, "us", 0, 200)
    worst_node, worst_dev = "", 0.0
    for line in LINES.values():
        for name, entry in report["lines"][line]["messages"].items():
            cycle = entry["cycle_ms"]
            if not cycle or "period_max_ms" not in entry:
                continue
            dev = 100 * max(entry["period_max_ms"] - cycle, cycle - entry["period_min_ms"]) / cycle
            if dev >= worst_dev:
                worst_node, worst_dev = name, dev
    verdict.add("cyclic frames: worst period deviation from GenMsgCycleTime", worst_dev, "%",
                0, 25, note=worst_node)
    for cause, effect in (("Info_InfoL", "MotorCommand_MotorL1"),
                          ("MotorCommand_MotorL1", "MotorStatus_MotorL1")):
        verdict.add(f"latency {cause} -> {effect} (p99)",
                    report["chains"][f"{cause}->{effect}"]["p99_ms"], "ms", 0, 4.0)
    for line in LINES.values():
        verdict.add(f"bus load {line}", kernel["lines"][line]["load"] * 100, "%", 0, 60)
        over = [entry["id"] for entry in report["lines"][line]["messages"].values()
                if "worst_response_us" in entry and "wcrt_bound_us" in entry
                and entry["worst_response_us"] > entry["wcrt_bound_us"] + 1e-6]
        verdict.add(f"{line}: messages over their static WCRT bound", len(over), "", 0, 0,
                    note=", ".join(over))
        checker = FrameChecker(database(line))
        for msg in frames[line]:
            if msg.timestamp >= SETTLE_S:
                checker.on_message_received(msg)
        bad = sum(sum(c.values()) for c in checker.report.counts.values())
        verdict.add(f"{line}: frame-content violations", bad, "", 0, 0)
    master = boards["Master"]["cpu"]
    verdict.add("master CPU load", master["load"] * 100, "%", 0, 60)
    verdict.add("master loop overruns", master["isrs"]["control"]["overruns"], "", 0, 0)
