"""The PALExo network as a system (:mod:`bench.systems.model`): both 1 Mbit/s lines, the
master and its 15 nodes (16 boards), the plant and the host, built from a :class:`Setup`, and
run on the one runner (:func:`bench.systems.runner.run_system`). What comes back adds the
plant's truth to what the runner returns.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

import can
import numpy as np

from bench.systems.model import Board, CanLine, Process, System
from bench.systems.palexo.c_nodes import adc_wiring, c_firmware, spi_wiring
from bench.systems.request import RunRequest
from bench.systems.runner import SystemRun, run_system
from firmware_emulators.firmware.palexo.network import CYCLE_NS, LINES, nodes, require_dbc
from firmware_emulators.firmware.palexo.nodes import MOTOR_OUTPUT_NS
from firmware_emulators.plant.palexo.plant import STEP_NS

if TYPE_CHECKING:
    from collections.abc import Sequence

    from bench.record.session import RecordingSession

MASTER = "Master"
# What the master compensates friction with: palexo-identify's least-squares fit, committed
# (bench/systems/palexo/identify.py writes it; a test checks it is what the scenario gives).
IDENTIFIED_FRICTION_FILE = "identified.json"


def identified_friction() -> list[float] | None:
    """The committed identification (None before the first identification was written)."""
    path = resources.files("bench.systems.palexo").joinpath(IDENTIFIED_FRICTION_FILE)
    if not path.is_file():
        return None
    return [float(v) for v in json.loads(path.read_text())["lsq"]]
# The plant wakes once a control cycle (firmware_emulators/plant/stepping.py): at the first
# step that sees the drivers' new currents (their ISR's end, rounded up), and computes the
# cycle's four steps then (7 us each in C). It used to wake at the sensors' instant too, to
# compute beside them on the other CPU; woken there, it is a publisher of the information
# boards' inputs woken with them, which keeps them from running ahead through their ADC's
# conversions (bench/bus/server/lookahead.py): three round trips a cycle more.
PLANT_CYCLE = CYCLE_NS // STEP_NS
PLANT_WAKES = (-(-MOTOR_OUTPUT_NS // STEP_NS) % PLANT_CYCLE,)


@dataclass(frozen=True)
class Setup:
    """What one run is: the wearer's motion, the master's mode, law, compensation, load."""

    motion: str
    mode: str
    controller: str = "smc-dob"
    compensation: str = "identified"
    load: float = 0.0
    duration_s: float = 6.0
    seed: int = 1
    clock: str = "virtual"
    master_extra_cycles: int = 0  # a firmware variant: extra cycles per control ISR
    node_params: tuple[tuple[str, str, str], ...] = ()  # (node, key, value): faults, variants
    plant_windowed: bool = True  # the plant woken at PLANT_WAKES of each cycle (False: every step)


@dataclass
class Run(SystemRun):
    """A PALExo run: the runner's, with the setup it was built from and the plant's truth."""

    setup: Setup
    truth: dict[str, np.ndarray]


def palexo_system(setup: Setup, workdir: Path) -> System:
    """The network of ``setup`` (the plant writes its truth to ``workdir/truth.npz``)."""
    plant = Process("plant", "firmware_emulators.plant.palexo.plant", (
        "--motion", setup.motion, "--load", str(setup.load), "--truth",
        str(workdir / "truth.npz"),
        *(("--cycle", str(PLANT_CYCLE), "--wake-at", ",".join(map(str, PLANT_WAKES)))
          if setup.plant_windowed else ())))
    host = Process("Host", "bench.systems.palexo.host", (
        "--mode", setup.mode, "--controller", setup.controller,
        "--compensation", setup.compensation, "--load", str(setup.load)),
        kernel_lines=(LINES["L"],))
    master = Board(MASTER, "f28335", "palexo-master", {"A": LINES["L"], "B": LINES["R"]}, {}, 1,
                   {"controller": setup.controller, "compensation": setup.compensation,
                    "extra_cycles": str(setup.master_extra_cycles),
                    "friction": ",".join(map(repr, identified_friction() or ())),
                    **{key: value for node, key, value in setup.node_params if node == MASTER}})
    boards = [master] + [
        Board(spec.name, spec.board, c_firmware(spec) or spec.firmware, {"A": spec.line}, {},
              spec.node_id,
              {"line": spec.line, **{key: value for node, key, value in setup.node_params
                                     if node == spec.name}}, spi_wiring(spec),
              *adc_wiring(spec))
        for spec in nodes()]
    return System(setup.motion, tuple(CanLine(line, 1_000_000, require_dbc(line))
                                      for line in LINES.values()),
                  tuple(boards), (), (plant, host), setup.seed, setup.duration_s)


def run_network(setup: Setup, where: RunRequest | Path, pin: bool | None = None,
                session: RecordingSession | None = None,
                observers: Sequence[can.Listener] = ()) -> Run:
    """One run of the PALExo network (``run.blf``, ``truth.npz``, the reports in the
    request's workdir, or in ``where`` for a plain run); the options are
    :func:`~bench.systems.runner.run_system`'s. By default a virtual-time run is on one CPU:
    each of its four instants a cycle wakes one or two processes, and a hand-over on one CPU
    is cheaper than a wake across CPUs (1.2-1.6x faster, docs/performance.md)."""
    request = where if isinstance(where, RunRequest) else RunRequest(where)
    workdir = request.workdir
    done: SystemRun = run_system(palexo_system(setup, workdir), workdir, setup.clock, pin,
                                 request.progress, session, observers, request.socket,
                                 machine=request.machine, faults=request.faults)
    return Run(done.system, done.log_path, done.boards, done.kernel, done.wall_s,
               done.startup_s, setup, dict(np.load(workdir / "truth.npz")))
