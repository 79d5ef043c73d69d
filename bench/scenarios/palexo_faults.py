"""What PALExo must do when a fault is injected, measured from the bus log.

The master supervises every node's cyclic frame (firmware/palexo/master.py): a node whose
frame is missing or fails its checksum for 3 consecutive cycles puts the master in its safe
state, in which every motor command is zero with Enable off and ``MasterStatus`` names the
node. So a fault that silences a node (crash, hang, silent) or starves a line (babble)
must end in the safe state, **within 3 control cycles of the first frame that did not
come**, naming the right node; faults the network rides through (error frames at a moderate
rate, a late frame, a bus-off from which the node recovers within the cycle) must not trip it.

A run with faults is judged by these reactions: the experiment's own measurements and the
timing limits stay in the table as information (a crashed node is expected to miss its
period), and the reactions are the checked rows.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bench.bus.fault_spec import FaultSpec, parse_fault
from bench.verdict import Measurement, Verdict
from firmware_emulators.firmware.palexo.master import SILENT_CYCLES
from firmware_emulators.firmware.palexo.network import CYCLE_NS, LINES, nodes

CYCLE_MS = CYCLE_NS / 1e6
# Bus-off is ridden through: the node recovers after 128 x 11 recessive bits, 1.4 ms of idle
# bus at 1 Mbit/s, and retransmits within the same cycle (measured: docs/faults.md).
SAFE_STATE = {"crash", "hang", "silent", "babble"}


def run_faults(kernel: dict[str, Any]) -> list[FaultSpec]:
    return [parse_fault(text) for text in kernel.get("fault_plan", [])]


def add_fault_reactions(verdict: Verdict, decoded: dict[str, Any], faults: list[FaultSpec]
                        ) -> None:
    if not faults:
        return
    as_information(verdict)
    status = decoded[LINES["L"]]["MasterStatus"]
    for fault in faults:
        start = fault.start_s
        safe_t = first_disabled_command(decoded, start)
        reached = float(not math.isnan(safe_t))
        name = fault.text
        if fault.kind not in SAFE_STATE:
            verdict.add(f"{name}: safe state reached", reached, "", 0, 0,
                        note="a fault the network rides through must not trip the master")
            continue
        verdict.add(f"{name}: safe state reached", reached, "", 1, 1,
                    note="the first motor command with Enable off, on either line")
        first_missed = first_missed_frame(decoded, fault)
        verdict.add(f"{name}: detection after the first missed frame",
                    (safe_t - first_missed) / (CYCLE_MS / 1e3), "cycles", 0, SILENT_CYCLES,
                    note=f"bus time; {SILENT_CYCLES} silent cycles put the master in its safe "
                         f"state (the first missed frame was due at {first_missed:.4f} s)")
        verdict.add(f"{name}: detection after the fault", (safe_t - start) * 1e3, "ms",
                    note=f"safe state at {safe_t:.4f} s of bus time")
        verdict.add(f"{name}: motor commands zero in the safe state",
                    float(commands_zero_after(decoded, safe_t)), "", 1, 1,
                    note="every MotorCommand on both lines: current 0, Enable off")
        named = status.signals["FaultNode"][(status.timestamps >= safe_t)
                                            & (status.signals["SafeState"] > 0)]
        expected = node_id(fault.target)
        verdict.add(f"{name}: MasterStatus names the node",
                    float(named.size > 0 and (expected is None or named[0] == expected)), "",
                    1, 1, note=f"FaultNode {int(named[0]) if named.size else 'never sent'}"
                    + (f", node {expected} expected" if expected is not None else
                       " (a line fault: any starved node)"))


def first_disabled_command(decoded: dict[str, Any], start: float) -> float:
    """Bus time of the first motor command with Enable off after ``start`` (NaN: none)."""
    times = [float(data.timestamps[off[0]]) for line, motor in (("L", "MotorL1"),
                                                                ("R", "MotorR1"))
             if (data := decoded[LINES[line]].get(f"MotorCommand_{motor}")) is not None
             and (off := np.flatnonzero((data.timestamps >= start)
                                        & (data.signals["Enable"] == 0))).size]
    return min(times) if times else float("nan")


def as_information(verdict: Verdict) -> None:
    note = "information in a fault run: judged by its reactions below"
    verdict.measurements[:] = [
        Measurement(m.name, m.value, m.unit, None, None,
                    f"{m.note}; {m.limits}, {note}" if m.note else f"{m.limits}, {note}")
        if m.limited else m for m in verdict.measurements]


def node_id(name: str) -> int | None:
    return next((spec.node_id for spec in nodes() if spec.name == name), None)


def first_missed_frame(decoded: dict[str, Any], fault: FaultSpec) -> float:
    """When the target's cyclic frame was first due and did not come (one cycle after its
    last one up to the fault); for a line fault, the fault's start."""
    spec = next((s for s in nodes() if s.name == fault.target), None)
    if spec is None:
        return fault.start_s
    stamps = [d.timestamps for name, d in decoded[spec.line].items()
              if name.endswith(f"_{spec.name}") and not name.startswith("Heartbeat")]
    if not stamps:
        return fault.start_s
    times = np.sort(np.concatenate(stamps))
    before = times[times <= fault.start_s]
    return float(before[-1]) + CYCLE_MS / 1e3 if before.size else fault.start_s


def commands_zero_after(decoded: dict[str, Any], t: float) -> bool:
    if math.isnan(t):  # never reached
        return False
    for line in LINES.values():
        for name, data in decoded[line].items():
            if not name.startswith("MotorCommand_"):
                continue
            keep = data.timestamps > t
            if np.any(data.signals["CurrentCommand"][keep] != 0) or np.any(
                    data.signals["Enable"][keep] != 0):
                return False
    return True
