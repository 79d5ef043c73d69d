"""The timing measurements every PALExo scenario makes from its bus log and board reports:
the master's loop period and jitter, each node's cyclic period against GenMsgCycleTime, the
latency from a sensor frame to the motor command that used it, bus load per line, observed
worst response time per line next to the static bound, master CPU load and overruns, and the
frame-content checker on both lines."""

from __future__ import annotations

from typing import Any

import can
import numpy as np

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


def periods(stamps: np.ndarray) -> np.ndarray:
    return np.diff(stamps[stamps >= SETTLE_S])


def add_timing(verdict: Verdict, frames: dict[str, list[can.Message]],
               decoded: dict[str, dict[str, Any]], boards: dict[str, Any],
               kernel: dict[str, Any]) -> None:
    left = decoded[LINES["L"]]
    cmd = left["MotorCommand_MotorL1"].timestamps
    gaps = periods(cmd) * 1e3
    verdict.add("master loop period", float(np.mean(gaps)), "ms", 3.999, 4.001)
    verdict.add("master loop jitter (max - min)", float(np.ptp(gaps)) * 1e3, "us", 0, 200)
    worst_node, worst_dev = "", 0.0
    for line in LINES.values():
        db = database(line)
        for spec in db.messages:
            if not spec.cycle_time or spec.name not in decoded[line]:
                continue
            gap = periods(decoded[line][spec.name].timestamps) * 1e3
            if len(gap) == 0:
                continue
            dev = 100 * float(np.max(np.abs(gap - spec.cycle_time))) / spec.cycle_time
            if dev >= worst_dev:
                worst_node, worst_dev = spec.name, dev
    verdict.add("cyclic frames: worst period deviation from GenMsgCycleTime", worst_dev, "%",
                0, 25, note=worst_node)
    # sensor frame -> the motor command computed from it (the next command after it)
    info = left["Info_InfoL"].timestamps
    info = info[info >= SETTLE_S]
    after = np.searchsorted(cmd, info)
    ok = after < len(cmd)
    latency = (cmd[after[ok]] - info[ok]) * 1e3
    verdict.add("latency Info_InfoL -> MotorCommand_MotorL1 (p99)",
                float(np.percentile(latency, 99)), "ms", 0, 4.0)
    status = left["MotorStatus_MotorL1"].timestamps
    nxt = np.searchsorted(status, cmd[cmd >= SETTLE_S])
    ok = nxt < len(status)
    chain = (status[nxt[ok]] - cmd[cmd >= SETTLE_S][ok]) * 1e3
    verdict.add("latency MotorCommand_MotorL1 -> MotorStatus_MotorL1 (p99)",
                float(np.percentile(chain, 99)), "ms", 0, 4.0)
    for line in LINES.values():
        stats = kernel["lines"][line]
        verdict.add(f"bus load {line}", stats["load"] * 100, "%", 0, 60)
        bounds = {r.can_id: r.response_ns / 1000 for r in bus_load(DBC_FILES[line]).results
                  if r.response_ns is not None}
        observed = {int(k, 16): v for k, v in stats["max_response_us"].items()}
        over = [fid for fid, v in observed.items() if fid in bounds and v > bounds[fid] + 1e-6]
        verdict.add(f"{line}: messages over their static WCRT bound", len(over), "", 0, 0,
                    note=", ".join(hex(f) for f in over))
        checker = FrameChecker(database(line))
        for msg in frames[line]:
            if msg.timestamp >= SETTLE_S:
                checker.on_message_received(msg)
        bad = sum(sum(c.values()) for c in checker.report.counts.values())
        verdict.add(f"{line}: frame-content violations", bad, "", 0, 0)
    master = boards["Master"]["cpu"]
    verdict.add("master CPU load", master["load"] * 100, "%", 0, 60)
    verdict.add("master loop overruns", master["isrs"]["control"]["overruns"], "", 0, 0)
