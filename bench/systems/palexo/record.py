"""What a PALExo run adds to its Rerun recording once it is over: the plant's truth and the
legs with the cylinders' chains in 3D, every board's counters, the kernel's transmit-queue
delays per message, the run's phases (each leg's stance and swing), faults (the master's safe
state and the node it names) and the verdict."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from bench.systems.palexo.system import Run
from bench.verdict import Verdict
from firmware_emulators.firmware.palexo.network import LINES, database
from firmware_emulators.plant.palexo import params as P

if TYPE_CHECKING:
    from bench.record.session import RecordingSession


def node_groups() -> dict[str, list[str]]:
    """Each node's messages, for the recording's blueprint (one time-series tab per node)."""
    from bench.record.layout import sender_groups  # only a recorded run needs rerun

    return sender_groups([database(line) for line in LINES.values()])


def record_end(session: RecordingSession, run: Run, verdict: Verdict,
               decoded: dict[str, Any]) -> None:
    end = run.setup.duration_s
    session.event(0.0, f"{verdict.scenario} {verdict.options}: {run.setup.mode}, "
                  f"{run.setup.duration_s:g} s of bus time, seed {run.setup.seed}")
    session.add_truth(run.truth)
    log_legs(session, run.truth)
    session.add_boards(run.boards, end)
    session.add_queue_delays({line: run.kernel["lines"][line]["max_queue_delay_us"]
                              for line in LINES.values()},
                             {line: database(line) for line in LINES.values()}, end)
    for side in ("left", "right"):
        contact = run.truth.get(f"{side}_on_ground")
        if contact is not None:
            for i in np.flatnonzero(np.diff(contact) != 0) + 1:
                phase = "stance" if contact[i] else "swing"
                session.event(float(run.truth["t"][i]), f"{side} leg: {phase}")
    status = decoded[LINES["L"]].get("MasterStatus")
    if status is not None:
        safe = status.signals["SafeState"] == 1
        for i in np.flatnonzero(np.diff(safe.astype(int)) == 1) + 1:
            session.event(float(status.timestamps[i]), "master in its safe state: node "
                          f"{int(status.signals['FaultNode'][i])} silent", "WARN")
    session.add_verdict(verdict, end)


def log_legs(session: RecordingSession, truth: dict[str, np.ndarray]) -> None:
    """Each leg (hip, knee, ankle, toe) and the cylinders' chains from their top anchors to
    the shoe, as 3D line strips over the run."""
    from bench.record.session import leg_points

    def angles(side: str, i: int) -> tuple[float, float, float]:
        hip, knee, ankle = (math.radians(float(truth[f"{side}.{j}"][i]))
                            for j in ("hip", "knee", "ankle"))
        return hip, knee, ankle

    for side, y in (("left", 0.1), ("right", -0.1)):
        def leg(i: int, side: str = side, y: float = y) -> list[list[list[float]]]:
            return [leg_points(*angles(side, i), P.THIGH, P.SHANK, y)]

        def chains(i: int, side: str = side, y: float = y) -> list[list[list[float]]]:
            hip, knee, ankle = angles(side, i)
            ax, _, az = leg_points(hip, knee, ankle, P.THIGH, P.SHANK, y)[2]
            foot = hip - knee + ankle
            return [[[tx, y, ty], [ax + sx * math.cos(foot), y, az + sx * math.sin(foot)]]
                    for (tx, ty), (sx, _) in zip(P.TOP_ANCHORS, P.SHOE_ANCHORS, strict=True)]

        session.add_strips(f"{side}/leg", truth["t"], leg)
        session.add_strips(f"{side}/chains", truth["t"], chains, 0.015)
