"""The TRANSP network as a system (:mod:`bench.systems.model`): one 1 Mbit/s line, six joint
nodes (F28335), the plant and the host controller, a python-can program that joins the line
through ``simcan`` as a timed participant. Built from a :class:`TranspSetup`, run on the one
runner; what comes back adds the plant's truth and the host's log to what the runner returns.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import can
import numpy as np

from bench.errors import ConfigError
from bench.systems.model import Board, CanLine, Process, System
from bench.systems.request import RunRequest
from bench.systems.runner import SystemRun, run_system
from firmware_emulators.firmware.transp.network import (
    HOST,
    LINE,
    NODE_IDS,
    NODES,
    message,
    require_dbc,
)
from firmware_emulators.plant.transp import params as P

if TYPE_CHECKING:
    from collections.abc import Sequence

    from bench.record.session import RecordingSession

MODES = ("exo-off", "transparent", "no-exo")


def last_joint_frame() -> int:
    """The six Joint frames leave together at each tick, in ID order: the last on the wire is
    the one with the highest ID."""
    return max(message(f"Joint_{node}").frame_id for node in NODES)

RATES_HZ = (100, 125, 200, 250, 500, 1000)  # a whole number of the plant's 1 ms steps


@dataclass(frozen=True)
class TranspSetup:
    mode: str = "transparent"
    cadence: float | None = None  # steps/min; None: the condition's, from the paper
    subject: int = 0
    seed: int = 1
    rate_hz: int = 500
    duration_s: float = 8.0
    clock: str = "virtual"
    node_params: tuple[tuple[str, str], ...] = ()  # faults, variants, for every joint node
    # the host is woken by the cycle's last Joint frame only (the ones before come with it):
    # the same run for a sixth of the host's wakes (tested against waking on every frame)
    wake_on_last: bool = True
    motion: str = "walk"  # or "step": the step up/down test

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ConfigError(f"unknown TRANSP mode {self.mode!r}; known: {', '.join(MODES)}")
        if self.rate_hz not in RATES_HZ:
            raise ConfigError(f"--rate {self.rate_hz}: the plant steps every 1 ms, so the rate "
                              f"is one of {', '.join(map(str, RATES_HZ))} Hz")
        low, high = P.CADENCE_RANGE
        if self.cadence is not None and not low <= self.cadence <= high:
            raise ConfigError(f"--cadence {self.cadence:g}: give {low:g} .. {high:g} steps per "
                              "minute (the normative gait stretched further is not a walk)")
        if self.subject < 0:
            raise ConfigError(f"--subject {self.subject}: give 0 (the mean subject) or more")

    @property
    def period_us(self) -> int:
        return 1_000_000 // self.rate_hz

    @property
    def steps_min(self) -> float:
        """The cadence the wearer walks at."""
        return P.cadence(self.mode, self.subject, self.seed) if self.cadence is None \
            else self.cadence

    @property
    def stride_s(self) -> float:
        return 120.0 / self.steps_min


@dataclass
class TranspRun(SystemRun):
    setup: TranspSetup
    truth: dict[str, np.ndarray]
    control: dict[str, np.ndarray]  # the host's log (on the test stand: the segment means)


def identify_host(setup: TranspSetup, workdir: Path) -> Process:
    """On the test stand the host identifies friction (:mod:`bench.systems.transp.identify`)
    instead of running the transparent law."""
    return Process(HOST, "bench.systems.transp.identify", (
        "--rate", str(setup.rate_hz), "--out", str(workdir / "friction.npz")), LINE,
        ("--bus-kwarg", "timed=true"))


def transp_system(setup: TranspSetup, workdir: Path) -> System:
    subject = P.subject(setup.subject, setup.seed)
    plant = Process("plant", "firmware_emulators.plant.transp.plant", (
        "--mode", setup.mode, "--cadence", repr(setup.steps_min), "--subject", str(setup.subject),
        "--seed", str(setup.seed), "--motion", setup.motion,
        "--period-us", str(setup.period_us), "--truth",
        str(workdir / "truth.npz")))
    host = identify_host(setup, workdir) if setup.motion == "stand" else Process(
        HOST, "bench.systems.transp.host", (
            "--mode", "exo-off" if setup.mode == "no-exo" else setup.mode,
            "--rate", str(setup.rate_hz), "--actuator-mass", str(P.ACTUATOR_MASS_KG),
            "--thigh", f"{subject.thigh_m:.4f}", "--shank", f"{subject.shank_m:.4f}",
            "--log", str(workdir / "control.npz")), LINE,
        ("--bus-kwarg", "timed=true",
         *(("--bus-kwarg", f"wake_on={last_joint_frame():#x}") if setup.wake_on_last else ())))
    params = {"period_us": str(setup.period_us), **dict(setup.node_params)}
    boards = tuple(Board(node, "f28335", "transp-joint", {"A": LINE}, {}, NODE_IDS[node], params)
                   for node in NODES)
    return System(f"transp-{setup.motion}-{setup.mode}",
                  (CanLine(LINE, 1_000_000, require_dbc()),), boards, (), (plant, host),
                  setup.seed, setup.duration_s)


def run_transp(setup: TranspSetup, where: RunRequest | Path,
               session: RecordingSession | None = None,
               observers: Sequence[can.Listener] = ()) -> TranspRun:
    """One run of the TRANSP system (in the request's workdir, or ``where`` for a plain
    run)."""
    request = where if isinstance(where, RunRequest) else RunRequest(where)
    workdir = request.workdir
    done = run_system(transp_system(setup, workdir), workdir, setup.clock, None,
                      request.progress, session, observers, request.socket,
                      machine=request.machine, faults=request.faults)
    control = workdir / ("friction.npz" if setup.motion == "stand" else "control.npz")
    return TranspRun(done.system, done.log_path, done.boards, done.kernel, done.wall_s,
                     done.startup_s, setup, dict(np.load(workdir / "truth.npz")),
                     dict(np.load(control)))
