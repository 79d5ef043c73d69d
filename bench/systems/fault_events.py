"""What the faults of a run did, as rows a user reads: the kernel's record (crashed, stopped,
resumed, babbling, bit errors, each at its bus time) and the boards' own faults with what
their controllers counted."""

from __future__ import annotations

from typing import Any

from bench.bus.reports import KernelStats
from bench.systems.fault_plan import FaultPlan


def fault_events(plan: FaultPlan, kernel: KernelStats,
                 boards: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    events = [dict(event) for event in kernel.get("faults", [])]
    for fault in plan.faults:
        if fault.layer != "board":
            continue
        report = boards.get(fault.target, {})
        suppressed = sum(c.get("suppressed", 0) for c in report.get("can", {}).values())
        events.append({"fault": fault.text, "bus_time_s": fault.start_s,
                       "event": f"{fault.kind} in the board" + (
                           f": {suppressed} transmit requests went nowhere"
                           if fault.kind == "silent" else "")})
    return sorted(events, key=lambda e: (e["bus_time_s"], e["fault"]))


def print_fault_events(events: list[dict[str, Any]], out: Any) -> None:
    from rich.table import Table

    table = Table(title="faults")
    for column in ("bus time", "fault", "what happened"):
        table.add_column(column, justify="right" if column == "bus time" else "left")
    for event in events:
        detail = {k: v for k, v in event.items() if k not in ("fault", "bus_time_s", "event")}
        what = event["event"] + (f" ({', '.join(f'{k} {v}' for k, v in detail.items())})"
                                 if detail else "")
        table.add_row(f"{event['bus_time_s']:.6f} s", event["fault"], what)
    out.print(table)
