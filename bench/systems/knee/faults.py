"""KNEE's reactions to faults (:mod:`bench.scenarios.fault_reactions`): each node supervises
the other for 20 ms (``SUPERVISION_CYCLES``). A lost EHA is flagged in ``KneeStatus``, sent
every 10th cycle; a lost main controller makes the EHA hold its position and report
``reference_lost`` in ``EhaStatus``, sent every cycle."""

from __future__ import annotations

from typing import Any

from bench.bus.reports import KernelStats
from bench.scenarios.fault_reactions import Reaction, add_reactions, run_faults, senders
from bench.units import NS_PER_S
from bench.verdict import Verdict
from firmware_emulators.firmware.knee.eha import FAULT
from firmware_emulators.firmware.knee.main import TELEMETRY_EVERY
from firmware_emulators.firmware.knee.network import (
    CYCLE_NS,
    EHA,
    LINE,
    MAIN,
    SUPERVISION_CYCLES,
    database,
)

CYCLE_S = CYCLE_NS / NS_PER_S
REACTIONS = (
    Reaction("the main controller flags the EHA as lost", frozenset({EHA}), LINE, "KneeStatus",
             "EhaLost", 1, (SUPERVISION_CYCLES + TELEMETRY_EVERY) * CYCLE_S,
             f"{SUPERVISION_CYCLES} cycles of supervision, then the next KneeStatus (every "
             f"{TELEMETRY_EVERY} cycles)"),
    Reaction("the EHA holds its position and reports the reference lost", frozenset({MAIN}),
             LINE, "EhaStatus", "Fault", FAULT["reference_lost"],
             (SUPERVISION_CYCLES + 1) * CYCLE_S,
             f"{SUPERVISION_CYCLES} cycles of supervision, then its next EhaStatus"),
)


def add_knee_reactions(verdict: Verdict, decoded: dict[str, Any],
                       kernel: KernelStats) -> None:
    add_reactions(verdict, {LINE: decoded}, run_faults(kernel), REACTIONS,
                  senders({LINE: database()}), CYCLE_S, {MAIN: (LINE,), EHA: (LINE,)})
