"""A short, readable end-of-run summary of a kernel report (rich table on stdout)."""

from __future__ import annotations

from rich.console import Console
from rich.table import Table

from bench.bus.reports import KernelStats
from bench.console import console as make_console


def print_summary(report: KernelStats, console: Console | None = None) -> None:
    console = console or make_console()
    table = Table(title=f"bus time {report['bus_time_s']:.6f} s ({report['clock']} clock, "
                  f"{report['realtime_factor']:.1f}x real time)")
    for column in ("line", "bitrate", "frames", "load", "peak 100 ms", "senders"):
        table.add_column(column, justify="left" if column == "line" else "right")
    for name, line in report["lines"].items():
        table.add_row(
            name, f"{line['bitrate']}", f"{line['frames']}", f"{100 * line['load']:.1f} %",
            f"{100 * line['peak_load']['100ms']:.1f} %", f"{len(line['per_sender'])}",
        )
    console.print(table)
    if report.get("ended"):
        console.print(f"run ended: {report['ended']}")
    for gone in report["departures"]:
        console.print(f"participant {gone['name']} left at {gone['bus_time_s']:.6f} s: "
                      f"{gone['reason']}")
    if report.get("delivery_lag_us", {}).get("frames"):
        lag = report["delivery_lag_us"]
        console.print(f"delivery lag: p50 {lag['p50']:.0f} us, p99 {lag['p99']:.0f} us, "
                      f"max {lag['max']:.0f} us over {lag['frames']:.0f} frames")
    readers = [(lag["p99"], who, on) for who, lines in report.get(
        "receiver_lag_us", {}).items() for on, lag in lines.items() if lag["frames"]]
    if readers:
        p99, who, on = max(readers)
        console.print(f"lag where the receivers read: worst p99 {p99:.0f} us ({who} on {on}, "
                      f"{len(readers)} receivers and lines)")
    late = {name: s["overruns"] for name, s in report.get("participant_steps_us", {}).items()
            if s.get("overruns")}
    if late:
        console.print("missed wakes (steps longer than their period): " + ", ".join(
            f"{name} {count}" for name, count in sorted(late.items())))
