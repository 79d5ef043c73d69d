"""TRANSP's reactions to faults (:mod:`bench.scenarios.fault_reactions`): the host computes a
cycle only once every node has reported in it, so a lost node stops the current commands at
once (TRANSP §II.D's host closes every loop); every node then unpowers its motor after 20 ms
without a valid command (``SUPERVISION_NS``), which its next ``Drive_<node>`` current monitor
shows. A joint at rest draws no current either, so under a fault the network rides through
it is the host's commands that must not stop (no node then goes 20 ms without one)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from bench.decode.bulk import decode_arrays
from bench.decode.line_frames import read_lines
from bench.scenarios.fault_reactions import Reaction, add_reactions, run_faults, senders
from bench.units import NS_PER_S
from bench.verdict import Verdict
from firmware_emulators.firmware.transp.network import (
    DRIVE_PERIOD_NS,
    LEGS,
    LINE,
    NODES,
    SUPERVISION_NS,
    database,
)

if TYPE_CHECKING:
    from bench.systems.transp.system import TranspRun


def reactions(cycle_s: float) -> tuple[Reaction, ...]:
    every = frozenset(NODES)
    return (
        *(Reaction("the host stops the current commands", every, LINE,
                   f"CurrentCommand_{leg}", None, 0, cycle_s,
                   "the host computes a cycle once every node reported in it")
          for leg in LEGS),
        *(Reaction(f"{node} unpowers its motor", every - {node}, LINE, f"Drive_{node}",
                   "MotorCurrent", 0, (SUPERVISION_NS + DRIVE_PERIOD_NS) / NS_PER_S + cycle_s,
                   "20 ms without a valid command, then its next Drive frame (every 10 ms)",
                   hold=3, absent_when_ridden=False)
          for node in NODES),
    )


def add_transp_reactions(verdict: Verdict, run: TranspRun) -> None:
    faults = run_faults(run.kernel)
    if not faults:
        return
    frames = read_lines(Path(run.log_path), [LINE])[LINE]
    decoded = decode_arrays(database(), frames.arrays())[0]
    cycle_s = run.setup.period_us / 1e6
    add_reactions(verdict, {LINE: decoded}, faults, reactions(cycle_s),
                  senders({LINE: database()}), cycle_s, dict.fromkeys(NODES, (LINE,)))
