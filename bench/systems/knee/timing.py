"""The KNEE run's timing measurements and report, as for PALExo: the loop period and jitter of
the main controller's command, each cyclic message against its WCRT bound, the command ->
status latency, bus load, the frame-content checker, the main controller's CPU load and
overruns; every limit derived from the design (the 1 ms cycle, the DBC's static analysis)."""

from __future__ import annotations

from functools import cache
from typing import Any

from bench.decode.line_frames import LineFrames
from bench.scenarios.timing_checks import (
    SETTLE_S,
    add_cyclic_deviation,
    add_line_checks,
)
from bench.systems.report import add_realtime_conditions, host_timed
from bench.timing.busload import bus_load
from bench.timing.report import TimingReport, board_cpu, timing_report
from bench.verdict import Signal, Verdict
from firmware_emulators.firmware.knee.network import CYCLE_NS, LINE, database, require_dbc

CHAINS = ((LINE, "EhaCommand", LINE, "EhaStatus"), (LINE, "KneeHostCommand", LINE, "KneeStatus"))


@cache
def static_analysis() -> Any:
    return bus_load(require_dbc())


def knee_report(frames: LineFrames, run: Any) -> TimingReport:
    bounds = {LINE: {r.can_id: r.response_ns / 1000 for r in static_analysis().results
                     if r.response_ns is not None}}
    return timing_report({LINE: frames}, {LINE: database()}, 1_000_000, SETTLE_S,
                         run.setup.duration_s, CHAINS, run.kernel["lines"], bounds, run.boards)


def add_knee_timing(verdict: Verdict, frames: LineFrames, run: Any) -> None:
    report = knee_report(frames, run)
    _, counters = run.telemetry()
    report["serial"] = {"gui": {**counters, "bytes": run.kernel["serial"]["gui"]["bytes"]}}
    verdict.report = report
    verdict.host_timing = host_timed(run.kernel)
    results = {r.name: r for r in static_analysis().results}
    command = report["lines"][LINE]["messages"]["EhaCommand"]
    blocking = (results["EhaCommand"].response_ns - results["EhaCommand"].wcet_ns) / 1e3
    verdict.add("main loop period", command["period_mean_ms"], "ms", 0.999, 1.001,
                note="the 1 ms timer; the mean of EhaCommand's periods, to 1 us", bus_time=True,
                req="KNEE-T1", signal=Signal(line=LINE, message="EhaCommand",
                                             field="period_mean_ms"))
    verdict.add("main loop jitter (max - min)",
                (command["period_max_ms"] - command["period_min_ms"]) * 1e3, "us", 0,
                2 * blocking, note="<= 2 x the blocking its ID can meet (R - C)", bus_time=True,
                req="KNEE-T2", signal=Signal(line=LINE, message="EhaCommand", field="spread_us"))
    add_cyclic_deviation(verdict, report, {LINE: static_analysis()})
    chain = report["chains"]["EhaCommand->EhaStatus"]
    verdict.add("latency EhaCommand -> EhaStatus (p99)", chain["p99_ms"], "ms", 0,
                CYCLE_NS / 1e6 + results["EhaStatus"].response_ns / 1e6,
                note="the EHA uses a command in its next 1 ms ISR, then its status is on the "
                     "wire within its WCRT", bus_time=True, req="KNEE-T3")
    add_line_checks(verdict, LINE, database(), static_analysis(), frames, report, run.kernel)
    main = board_cpu(run.boards["Main"])
    budget = 100 * (1 - results["EhaCommand"].response_ns / CYCLE_NS)
    verdict.add("main controller CPU load", main["load"] * 100, "%", 0, budget,
                note="its ISR and the command's WCRT must fit the 1 ms cycle", req="KNEE-T4")
    realtime = run.setup.clock == "realtime"
    control = main["isrs"]["controlISR"]  # (the C firmware's ISR, by its name)
    verdict.add_misses("main controller overruns", control["overruns"], control.get("runs", 0),
                       realtime, "ISR runs", req="KNEE-T4")
    control = board_cpu(run.boards["Eha"])["isrs"]["controlISR"]
    verdict.add_misses("EHA node overruns", control["overruns"], control.get("runs", 0),
                       realtime, "ISR runs")
    add_realtime_conditions(verdict, run.kernel, run.setup.clock)
