"""The KNEE network as a system (:mod:`bench.systems.model`): one 1 Mbit/s line, the F28379D
main controller with its SCI on the GUI link, the EHA node, the plant and the host, built from
a :class:`KneeSetup` and run on the one runner. What comes back adds the plant's truth and the
GUI link's bytes (as the host received them) to what the runner returns.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import can
import numpy as np

from bench.bus.fault_spec import parse_fault
from bench.systems.knee.c_nodes import EHA_ADC, eha_firmware, main_firmware, main_wiring
from bench.systems.knee.host import read_serial_log
from bench.systems.model import Board, CanLine, Process, SerialLink, System
from bench.systems.request import RunRequest
from bench.systems.runner import SystemRun, run_system
from firmware_emulators.firmware.knee import telemetry as T
from firmware_emulators.firmware.knee.network import (
    EHA,
    GUI_LINK,
    LINE,
    MAIN,
    NODE_IDS,
    require_dbc,
)

if TYPE_CHECKING:
    from collections.abc import Sequence

    from bench.record.session import RecordingSession


@dataclass(frozen=True)
class KneeSetup:
    motion: str  # walk or sit-to-stand
    cadence: float = 90.0  # steps per minute
    step_length_m: float = 0.7
    threshold_v: float = 0.3
    polarity: str = "above"
    k: int = 20
    duration_s: float = 10.0
    seed: int = 1
    clock: str = "virtual"
    garbage_at_s: float | None = None  # a burst of random bytes on the GUI link
    garbage_bytes: int = 48
    eha_params: tuple[tuple[str, str], ...] = ()  # k_rpm, lambda, phi: the EHA's law
    main_params: tuple[tuple[str, str], ...] = ()  # firmware variants of the main controller

    @property
    def mode(self) -> str:
        return "walk" if self.motion == "walk" else "sit_to_stand"


@dataclass
class KneeRun(SystemRun):
    setup: KneeSetup
    truth: dict[str, np.ndarray]
    serial_times_ns: list[int]
    serial_bytes: bytes
    _telemetry: tuple[list[tuple[int, T.Telemetry]], dict[str, int]] | None = field(
        default=None, repr=False, compare=False)

    def telemetry(self) -> tuple[list[tuple[int, T.Telemetry]], dict[str, int]]:
        """Every frame the host received (bus time of its delimiter, sample) and the
        decoder's counters; decoded once, on first use."""
        if self._telemetry is None:
            self._telemetry = self._decode()
        return self._telemetry

    def _decode(self) -> tuple[list[tuple[int, T.Telemetry]], dict[str, int]]:
        decoder = T.StreamDecoder()
        out: list[tuple[int, T.Telemetry]] = []
        for t, byte in zip(self.serial_times_ns, self.serial_bytes, strict=True):
            out += [(t, sample) for sample in decoder.feed(bytes((byte,)))]
        return out, decoder.counters()


def knee_system(setup: KneeSetup, workdir: Path) -> System:
    plant = Process("plant", "firmware_emulators.plant.knee.plant", (
        "--motion", setup.motion, "--cadence", str(setup.cadence), "--step-length",
        str(setup.step_length_m), "--seed", str(setup.seed), "--truth",
        str(workdir / "truth.npz")))
    host = Process("Host", "bench.systems.knee.host", (
        "--mode", setup.mode, "--k", str(setup.k), "--serial-log", str(workdir / "gui.bin")),
        kernel_lines=(LINE,))
    processes = [plant, host]
    garbage = () if setup.garbage_at_s is None else (parse_fault(
        f"serial-garbage:{GUI_LINK}@{setup.garbage_at_s:g},count={setup.garbage_bytes},"
        f"seed={setup.seed}"),)
    main_params = {"threshold_v": str(setup.threshold_v), "polarity": setup.polarity,
                   "k": str(setup.k), **dict(setup.main_params)}
    main = Board(MAIN, "f28379d", main_firmware(main_params), {"A": LINE}, {"A": GUI_LINK},
                 NODE_IDS[MAIN], main_params, *main_wiring(main_params))
    eha = Board(EHA, "f28335", eha_firmware(dict(setup.eha_params)), {"A": LINE}, {},
                NODE_IDS[EHA], dict(setup.eha_params), adc=EHA_ADC)
    return System(f"knee-{setup.motion}", (CanLine(LINE, 1_000_000, require_dbc()),),
                  (main, eha), (SerialLink(GUI_LINK, T.BAUD),), tuple(processes), setup.seed,
                  setup.duration_s, faults=garbage)


def run_knee(setup: KneeSetup, where: RunRequest | Path,
             session: RecordingSession | None = None,
             observers: Sequence[can.Listener] = ()) -> KneeRun:
    """One run of the KNEE system (in the request's workdir, or ``where`` for a plain run)."""
    request = where if isinstance(where, RunRequest) else RunRequest(where)
    workdir = request.workdir
    done = run_system(knee_system(setup, workdir), workdir, setup.clock, None,
                      request.progress, session, observers, request.socket,
                      machine=request.machine, faults=request.faults)
    times, data = read_serial_log(workdir / "gui.bin")
    return KneeRun(done.system, done.log_path, done.boards, done.kernel, done.wall_s,
                   done.startup_s, setup, dict(np.load(workdir / "truth.npz")), times, data)
