"""A KNEE run's Rerun recording: the CAN line live (as for PALExo), and at the end the plant's
truth, the boards, the GUI link's telemetry under ``/serial/gui/...`` with the fuzzy rules'
firing strengths under ``/serial/gui/fuzzy/firing1..4``, phase events and the verdict."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from bench.record.spec import RecordSpec
from bench.units import NS_PER_S
from bench.verdict import Verdict
from firmware_emulators.firmware.knee.network import GUI_LINK, LINE, database
from firmware_emulators.firmware.knee.telemetry import FIELDS

if TYPE_CHECKING:
    from bench.record.session import RecordingSession
    from bench.systems.knee.system import KneeRun, KneeSetup


def open_session(record: RecordSpec | None, setup: KneeSetup) -> RecordingSession | None:
    if record is None:
        return None
    from bench.record.layout import sender_groups  # rerun: only a recorded run needs it
    from bench.record.session import RecordingSession

    return RecordingSession(record.path, {LINE: database()}, sender_groups([database()]),
                            record.spawn,
                            record.connect, f"hil-bench knee-{setup.motion}")


def record_end(session: RecordingSession, run: KneeRun, verdict: Verdict) -> None:
    from bench.record.layout import serial_path

    end = run.setup.duration_s
    session.event(0.0, f"{verdict.scenario} {verdict.options}: {run.setup.motion}, "
                  f"{end:g} s of bus time, seed {run.setup.seed}")
    session.add_truth(run.truth)
    session.add_boards(run.boards, end)
    samples, _ = run.telemetry()
    if samples:
        times = np.array([t for t, _ in samples], dtype=float) / NS_PER_S
        series = {}
        for field in FIELDS:
            values = np.array([getattr(s, field) for _, s in samples], dtype=float)
            where = f"fuzzy/{field}" if field.startswith("firing") else field
            series[serial_path(GUI_LINK, where)] = values
        session.add_series(series, times)
    stance = run.truth["left_stance"]
    for i in np.flatnonzero(np.diff(stance) != 0) + 1:
        session.event(float(run.truth["t"][i]), f"left leg: {'stance' if stance[i] else 'swing'}")
    session.add_verdict(verdict, end)
