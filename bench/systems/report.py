"""The timing report of a system's run: what ``hil-bench up`` writes and the pytest plugin
returns, built by :func:`bench.timing.report.timing_report` from the run's log and the lines'
DBC files."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from bench.systems.runner import SystemRun


def system_report(done: SystemRun) -> dict[str, Any]:
    """The timing report of a system's run, from its DBCs (lines without one are counted by
    the kernel only), and its boards."""
    from bench.contract.dbc import load_dbc
    from bench.decode.logs import frames_by_line
    from bench.timing.report import timing_report

    system = done.system
    dbcs = {line.name: line.dbc for line in system.lines if line.dbc is not None}
    frames = frames_by_line(done.log_path, [line.name for line in system.lines])
    report = timing_report(frames, {name: load_dbc(path) for name, path in dbcs.items()},
                           {line.name: line.bitrate for line in system.lines}, 0.0,
                           system.duration_s, kernel_lines=done.kernel["lines"],
                           boards=done.boards)
    report["system"] = system.name
    return report


def system_verdict(system: Any, report: dict[str, Any]) -> Any:
    """The verdict of a run against its system's limits: one measurement per limit, read off
    the timing report (a field the report does not have is NaN, which fails)."""
    from bench.verdict import Verdict

    verdict = Verdict(system.name, {}, bus_s=system.duration_s, report=report)
    for limit in system.limits:
        verdict.add(limit.name, limit.read(report), "", limit.low, limit.high)
    return verdict
