"""A TRANSP run's Rerun recording: the line live (every Joint, Drive and command signal,
decoded by the DBC: angles, sensor torques, currents), and at the end the plant's truth (the
cuffs' tau_HRI, both the wearer's and the exoskeleton's angles, the actuators' torque), the
host's own view (its tau_HRI estimate, tau_dyn, its torque commands, each leg's phase), both
legs in 3D (the wearer's and the device's side by side), each heel's trajectory from the hip
(``/gait/<leg>/heel_x``, ``heel_y``: the paper's Fig. 7b), the boards, phase events and the
verdict."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from bench.record.spec import RecordSpec
from firmware_emulators.firmware.transp.network import LINE, database

if TYPE_CHECKING:
    from bench.record.session import RecordingSession
    from bench.systems.transp.system import TranspRun, TranspSetup
    from bench.verdict import Verdict

HOST_COLUMNS = ("hri", "tau_dyn", "torque", "current")


def open_session(record: RecordSpec | None, setup: TranspSetup) -> RecordingSession | None:
    if record is None:
        return None
    from bench.record.layout import sender_groups  # rerun: only a recorded run needs it
    from bench.record.session import RecordingSession

    return RecordingSession(record.path, {LINE: database()}, sender_groups([database()]),
                            record.spawn, record.connect, f"hil-bench transp-{setup.mode}")


def _legs_3d(session: RecordingSession, run: TranspRun) -> None:
    from bench.record.session import leg_points
    from firmware_emulators.plant.transp import params as P

    person = P.subject(run.setup.subject, run.setup.seed)
    truth = run.truth
    for side, y in (("left", 0.12), ("right", -0.12)):
        for who, key, offset in (("wearer", "q_h", 0.0), ("exoskeleton", "q_e", 0.04)):
            columns = [truth[f"{side}_{joint}_{key}"] for joint in ("hip", "knee", "ankle")]

            def strips(i: int, columns: list[np.ndarray] = columns,
                       y: float = y + offset) -> list[list[list[float]]]:
                hip, knee, ankle = (float(c[i]) for c in columns)
                return [leg_points(hip, knee, ankle, person.thigh_m, person.shank_m, y)]

            session.add_strips(f"{side}/{who}", truth["t"], strips,
                               0.012 if who == "wearer" else 0.008)


def _heels(session: RecordingSession, run: TranspRun) -> None:
    from firmware_emulators.plant.transp import params as P
    from firmware_emulators.plant.transp.kinematics import heel

    person = P.subject(run.setup.subject, run.setup.seed)
    series = {}
    for side in ("left", "right"):
        x, y = heel(person, *(run.truth[f"{side}_{j}_q_h"] for j in ("hip", "knee", "ankle")))
        series[f"/gait/{side}/heel_x"], series[f"/gait/{side}/heel_y"] = x, y
    session.add_series(series, run.truth["t"])


def record_end(session: RecordingSession, run: TranspRun, verdict: Verdict) -> None:
    end = run.setup.duration_s
    session.event(0.0, f"{verdict.scenario} {verdict.options}: {run.setup.mode}, subject "
                  f"{run.setup.subject}, {end:g} s of bus time, seed {run.setup.seed}")
    session.add_truth(run.truth)
    control = run.control
    if len(control.get("t", ())):
        series = {f"/host/{key.replace('_', '/', 2)}": control[key] for key in control
                  if key.endswith(HOST_COLUMNS) or key.startswith("stance_")}
        session.add_series(series, control["t"])
    _legs_3d(session, run)
    _heels(session, run)
    session.add_boards(run.boards, end)
    for side in ("left", "right"):
        stance = (run.truth[f"on_ground_{side}"] > 0.5).astype(int)
        for i in np.flatnonzero(np.diff(stance) != 0) + 1:
            session.event(float(run.truth["t"][i]),
                          f"{side} leg: {'stance' if stance[i] else 'swing'}")
    session.add_verdict(verdict, end)
