"""A recording session for a scenario run: the Rerun recording (to a file, a spawned viewer
or a remote one), the recorder attached live to every line as an untimed simcan observer, and
what only the end of a run knows (the plant's truth, the boards' counters, the verdict).

Crash safety: the recorder's blocks are flushed to the file twice a second, so a killed run
leaves a readable file up to the last flush; ``close`` (normal end, SIGINT, SIGTERM) writes
the footer.
"""

from __future__ import annotations

import math
import threading
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr

from bench.bus.client.observers import LineObservers
from bench.bus.faults import STATE_CODES
from bench.errors import BenchError
from bench.record.layout import TIMELINE, WORLD, blueprint, node_path, plant_path, stats_path
from bench.record.recorder import BusRecorder
from bench.timing.report import board_cpu
from bench.verdict import Verdict

FLUSH_S = 0.5
ERROR_STATES = {state.value: code for state, code in STATE_CODES.items()}  # as a scalar
LEG_RATE_HZ = 50


def leg_points(hip: float, knee: float, ankle: float, thigh_m: float, shank_m: float,
               y: float, foot_m: float = 0.2) -> list[list[float]]:
    """Hip, knee, ankle and toe in the sagittal plane at lateral offset ``y`` (angles in rad:
    hip flexion, knee flexion, ankle dorsiflexion, 0 standing)."""
    kx, kz = thigh_m * math.sin(hip), -thigh_m * math.cos(hip)
    ax, az = kx + shank_m * math.sin(hip - knee), kz - shank_m * math.cos(hip - knee)
    foot = hip - knee + ankle
    return [[0.0, y, 0.0], [kx, y, kz], [ax, y, az],
            [ax + foot_m * math.cos(foot), y, az + foot_m * math.sin(foot)]]


class RecordingSession:
    def __init__(self, path: Path | None, dbs: dict[str, Any], groups: dict[str, list[str]],
                 spawn: bool = False, connect: str | None = None,
                 name: str = "hil-bench") -> None:
        self.rec = rr.RecordingStream(name)
        self.blueprint = blueprint(list(dbs), groups)
        sinks: list[Any] = []
        if path is not None:
            sinks.append(rr.FileSink(str(path)))
        if connect is not None:
            sinks.append(rr.GrpcSink(connect))
        if spawn:
            self.rec.spawn(connect=False)
            sinks.append(rr.GrpcSink())
        self.rec.set_sinks(*sinks, default_blueprint=self.blueprint)
        self.recorder = BusRecorder(self.rec, dbs)
        self._observers = LineObservers(list(dbs), [self.recorder], "recorder")
        self._stop = threading.Event()
        self._flusher = threading.Thread(target=self._flush_often, name="rrd-flush",
                                         daemon=True)
        self.closed = False
        self.error: Exception | None = None  # what stopped the flushing thread, if anything

    def attach(self, socket: Path) -> None:
        """Observe every line of the kernel at ``socket`` (before bus time starts)."""
        self._observers.attach(socket)
        self._flusher.start()

    def _flush_often(self) -> None:
        try:
            while not self._stop.wait(FLUSH_S):
                self.recorder.flush()
        except Exception as exc:  # kept, and raised by detach: no silently dead thread
            self.error = exc

    def detach(self) -> None:
        self._stop.set()
        if self._flusher.is_alive():
            self._flusher.join(timeout=5)
        self._observers.detach()
        if self.error is not None:
            raise BenchError(f"the recorder stopped: {self.error}") from self.error
        self.recorder.flush(final=True)

    def add_truth(self, truth: dict[str, np.ndarray]) -> None:
        t = truth["t"]
        for key, values in truth.items():
            if key == "t":
                continue
            self.rec.send_columns(plant_path(key), indexes=[rr.TimeColumn(TIMELINE, duration=t)],
                                  columns=rr.Scalars.columns(scalars=np.asarray(values, float)))

    def add_series(self, paths_values: dict[str, np.ndarray], times_s: np.ndarray) -> None:
        """Scalar series at ``times_s`` under their entity paths (a serial link's fields)."""
        for path, values in paths_values.items():
            self.rec.send_columns(path, indexes=[rr.TimeColumn(TIMELINE, duration=times_s)],
                                  columns=rr.Scalars.columns(scalars=np.asarray(values, float)))

    def add_strips(self, entity: str, times_s: np.ndarray, strips: Any,
                   radius: float = 0.01) -> None:
        """3D line strips at each of ``times_s``: ``strips(i)`` gives the strips at index i
        (a leg's joints, the chains): the legs in 3D, at most LEG_RATE_HZ frames a second."""
        step = max(1, round(1.0 / LEG_RATE_HZ / float(np.median(np.diff(times_s)))))
        for i in range(0, len(times_s), step):
            self.rec.set_time(TIMELINE, duration=float(times_s[i]))
            self.rec.log(f"{WORLD}/{entity}", rr.LineStrips3D(strips(i), radii=radius))

    def add_boards(self, boards: dict[str, Any], end_s: float) -> None:
        self.rec.set_time(TIMELINE, duration=end_s)
        for node, report in boards.items():
            cpu = board_cpu(report)
            values = {"cpu_load_percent": 100 * cpu["load"],
                      "overruns": sum(i["overruns"] for i in cpu["isrs"].values())}
            for module, can_report in report.get("can", {}).items():
                values[f"can_{module}/tec"] = can_report["tec"]
                values[f"can_{module}/rec"] = can_report["rec"]
                values[f"can_{module}/error_state"] = ERROR_STATES.get(can_report["state"], -1)
            for what, value in values.items():
                self.rec.log(node_path(node, what), rr.Scalars(float(value)))

    def add_queue_delays(self, delays: dict[str, dict[str, float]], dbs: dict[str, Any],
                         end_s: float) -> None:
        """The kernel's longest transmit-queue delay per message (one value per run)."""
        self.rec.set_time(TIMELINE, duration=end_s)
        for line, per_id in delays.items():
            names = {hex(m.frame_id): m.name for m in dbs[line].messages}
            for frame_id, delay in per_id.items():
                name = names.get(frame_id, frame_id)
                self.rec.log(stats_path(line, f"max_queue_delay_us/{name}"),
                             rr.Scalars(float(delay)))

    def add_verdict(self, verdict: Verdict, end_s: float) -> None:
        """Each measurement and the verdict, as events at the run's end."""
        for m in verdict.measurements:
            self.event(end_s, f"{m.name} = {m.value:.4g} {m.unit} [{m.limits}] {m.outcome}",
                       "ERROR" if m.passed is False else "INFO")
        self.event(end_s, f"{verdict.scenario}: {'PASS' if verdict.passed else 'FAIL'}",
                   "INFO" if verdict.passed else "ERROR")

    def event(self, bus_time_s: float, text: str, level: str = "INFO") -> None:
        self.recorder.event(bus_time_s, text, level)

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        self.detach()
        self.rec.flush()
        self.rec.disconnect()
