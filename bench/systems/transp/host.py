"""The TRANSP host controller: a plain python-can program, the PC that closes the loop.

    python -m bench.systems.transp.host --interface simcan --channel transp \\
        --bus-kwarg timed=true --mode transparent
    python -m bench.systems.transp.host --interface socketcan --channel can0 --duration 60

It waits for the six ``Joint_<node>`` frames of a cycle (the filters let nothing else in),
runs the transparent law (:mod:`bench.systems.transp.control`) on both legs, with the gait phase of
each from its insole's FSRs, and sends ``CurrentCommand_Left`` and ``_Right``: a loop paced by
the nodes' sampling, as a PC on a real rig would run it. A cycle is run once every node has
reported in it; a node that reports twice first (another's frame late or lost, or nodes whose
clocks drift apart on a real bus) only refreshes its values, and the cycle is counted late. So
the host never computes more often than its slowest node samples, and a node that falls silent
stops the commands, which every node's supervision turns into unpowered motors.

Nothing here knows which bus it is on: on ``simcan`` with ``timed=true`` it is a timed
participant of the kernel (deterministic, bus time stands still while it computes); on any
other python-can interface it runs in real time.

``--log FILE`` keeps what the controller saw and did each cycle (``.npz``: the bus time of the
cycle's last frame, each joint's angle, sensor torque, tau_HRI estimate, tau_dyn, torque and
current command, each leg's stance) for the scenario's measures and the recording.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import can
import numpy as np

from bench.contract.codec import codec
from bench.contract.e2e import protect, valid_checksum
from bench.errors import BenchError, ConfigError
from bench.systems.transp.control import LegController
from bench.user_files import output_file
from firmware_emulators.firmware.transp.network import JOINTS, LEGS, database

MODES = ("exo-off", "transparent")
COLUMNS = ("angle", "sensor", "hri", "tau_dyn", "torque", "current")
# Stance when the insole's heel + toe load passes STANCE_KGF, swing when it falls under half
# of that (hysteresis): about 4 % of the body's weight, so the phase changes within a few
# tens of ms of contact and lift-off (the pendulum of Eqs. 1-4 changes with it).
STANCE_KGF = 3.0


class CycleAssembler:
    """Gathers one cycle's ``Joint_<node>`` frames; says when a cycle is ready to compute."""

    def __init__(self, db: Any) -> None:
        self.specs = {db.get_message_by_name(f"Joint_{j}{leg}").frame_id:
                      (f"{j}{leg}", db.get_message_by_name(f"Joint_{j}{leg}"))
                      for leg in LEGS for j in JOINTS}
        self.latest: dict[str, dict[str, float]] = {}
        self.seen: set[str] = set()
        self.late_now = False
        self.rejected = 0  # a bad checksum or an unknown ID
        self.late = 0  # cycles in which some node reported twice before the last one came

    def filters(self) -> list[dict[str, int]]:
        return [{"can_id": frame_id, "can_mask": 0x7FF} for frame_id in sorted(self.specs)]

    def add(self, message: can.Message) -> bool:
        """Take one frame; True when it completes a cycle (every node has reported)."""
        entry = self.specs.get(message.arbitration_id)
        data = bytes(message.data)
        if entry is None or message.is_remote_frame or not valid_checksum(entry[1], data):
            self.rejected += 1
            return False
        node, spec = entry
        self.latest[node] = codec(spec).decode(data)
        if node in self.seen:
            self.late_now = True
        self.seen.add(node)
        if len(self.seen) == len(self.specs):
            self.late += self.late_now
            self.seen.clear()
            self.late_now = False
            return True
        return False


class TranspHost:
    """The law on both legs, and the log of what it did."""

    def __init__(self, mode: str, rate_hz: float, actuator_mass_kg: float, thigh_m: float,
                 shank_m: float, stance_kgf: float = STANCE_KGF, keep_log: bool = True) -> None:
        self.db = database()
        self.keep_log = keep_log  # without --log nothing accumulates, however long it runs
        self.mode, self.dt = mode, 1.0 / rate_hz
        self.stance_kgf = stance_kgf
        self.legs = [LegController(actuator_mass_kg, thigh_m, shank_m) for _ in LEGS]
        self.stance = [True, True]
        self.commands = [self.db.get_message_by_name(f"CurrentCommand_{leg}") for leg in LEGS]
        self.counter = 0
        self.log: dict[str, list[float]] = {"t": [], "wall": [], "stance_left": [],
                                            "stance_right": []}
        for leg in LEGS:
            for joint in JOINTS:
                for what in COLUMNS:
                    self.log[f"{leg}_{joint}_{what}".lower()] = []
        # each cycle's columns, per leg and joint, and the command's signal names: made once
        self._columns = [[[self.log[f"{leg}_{joint}_{what}".lower()] for what in COLUMNS]
                          for joint in JOINTS] for leg in LEGS]
        self._stance_columns = [self.log[f"stance_{leg.lower()}"] for leg in LEGS]
        self._current_names = [f"{joint}Current" for joint in JOINTS]
        self._nodes = [[f"{joint}{leg}" for joint in JOINTS] for leg in LEGS]

    def _stance(self, k: int, sample: dict[str, float]) -> bool:
        load = sample["FsrHeel"] + sample["FsrToe"]
        if load > self.stance_kgf:
            self.stance[k] = True
        elif load < self.stance_kgf / 2:
            self.stance[k] = False
        return self.stance[k]

    def step(self, latest: dict[str, dict[str, float]], t: float) -> list[can.Message]:
        """One cycle on the newest samples: the two command frames to send."""
        out = []
        log = self.log if self.keep_log else None
        if log is not None:
            log["t"].append(t)
            log["wall"].append(time.perf_counter())
        for k in range(len(LEGS)):
            samples = [latest[node] for node in self._nodes[k]]
            stance = self._stance(k, samples[2])
            if log is not None:
                self._stance_columns[k].append(float(stance))
            angles = [math.radians(s["Angle"]) for s in samples]
            sensor = [s["SensorTorque"] for s in samples]
            result = self.legs[k].step(self.dt, angles, sensor, stance)
            powered = self.mode == "transparent"
            currents = result.current if powered else [0.0, 0.0, 0.0]
            for j, columns in enumerate(self._columns[k] if log is not None else ()):
                row = (samples[j]["Angle"], sensor[j], result.hri[j], result.tau_dyn[j],
                       result.torque[j], currents[j])
                for column, value in zip(columns, row, strict=True):
                    column.append(value)
            signals = dict(zip(self._current_names, currents, strict=True))
            signals["Enable"] = int(powered)
            spec = self.commands[k]
            out.append(can.Message(arbitration_id=spec.frame_id, is_extended_id=False,
                                   data=protect(spec, signals, self.counter)))
        self.counter += 1
        return out

    def save(self, path: Path, counters: dict[str, int]) -> None:
        columns = {k: np.asarray(v) for k, v in {**self.log, **counters}.items()}
        np.savez(path, **columns)  # type: ignore[arg-type]


def bus_kwargs(items: Sequence[str], interface: str, socket: str | None) -> dict[str, Any]:
    """The bus's keyword arguments: ``--bus-kwarg KEY=VALUE`` items, and on simcan the
    kernel's socket and bus-time stamps (the host's log and schedule are in bus time)."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ConfigError(f"--bus-kwarg {item!r}: give KEY=VALUE")
        out[key] = value
    if interface == "simcan":
        out.setdefault("timestamps", "bus")
        if socket is not None:
            out.setdefault("socket", socket)
    return out


def run(bus: can.BusABC, host: TranspHost, duration_s: float | None) -> dict[str, int]:
    """Until the run ends (simcan), ``duration_s`` of wall time passes, or SIGTERM / SIGINT;
    the counters of what went wrong."""
    cycles = CycleAssembler(host.db)
    bus.set_filters(cycles.filters())  # type: ignore[arg-type]
    send_errors = 0
    deadline = None if duration_s is None else time.monotonic() + duration_s
    timeout = 20 * host.dt  # nothing for 20 cycles: look at the deadline, then wait again
    try:
        while deadline is None or time.monotonic() < deadline:
            message = bus.recv(timeout)
            if message is None or not cycles.add(message):
                continue
            for command in host.step(cycles.latest, message.timestamp):
                try:
                    bus.send(command, timeout=host.dt)
                except can.CanOperationError:
                    if getattr(bus, "ended", None):
                        raise
                    send_errors += 1
    except can.CanOperationError:
        if not getattr(bus, "ended", None):
            raise  # the simulated run being over is the one expected end
    except KeyboardInterrupt:
        pass
    return {"send_errors": send_errors, "rejected": cycles.rejected, "late": cycles.late}


def _stop(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--interface", default="simcan", help="any python-can interface")
    parser.add_argument("--channel", default="transp")
    parser.add_argument("--bitrate", type=int, help="for adapters that set it")
    parser.add_argument("--bus-kwarg", action="append", default=[], metavar="KEY=VALUE",
                        help="more arguments for can.Bus (repeatable)")
    parser.add_argument("--socket", help="simcan: the kernel's socket")
    parser.add_argument("--mode", default="transparent", choices=MODES)
    parser.add_argument("--rate", type=float, default=500.0, help="the nodes' rate, Hz")
    parser.add_argument("--actuator-mass", type=float, default=1.2, help="kg, per actuator")
    parser.add_argument("--thigh", type=float, default=0.431, help="the wearer's, m")
    parser.add_argument("--shank", type=float, default=0.433, help="the wearer's, m")
    parser.add_argument("--stance-kgf", type=float, default=STANCE_KGF,
                        help="insole load above which a leg is in stance")
    parser.add_argument("--duration", type=float, help="stop after this many seconds")
    parser.add_argument("--log", type=Path,
                        help="the controller's log (.npz; kept in memory until the end)")
    args = parser.parse_args(argv)
    signal.signal(signal.SIGTERM, _stop)
    try:
        if not 50 <= args.rate <= 2000:
            raise ConfigError(f"--rate {args.rate:g}: give 50 .. 2000 Hz")
        if args.log is not None:
            output_file(args.log, "--log")  # before the run, not after it
        kwargs = bus_kwargs(args.bus_kwarg, args.interface, args.socket)
        if args.bitrate is not None:
            kwargs["bitrate"] = args.bitrate
        host = TranspHost(args.mode, args.rate, args.actuator_mass, args.thigh, args.shank,
                          args.stance_kgf, keep_log=args.log is not None)
        with can.Bus(interface=args.interface, channel=args.channel, name="Host",
                     **kwargs) as bus:
            counters = run(bus, host, args.duration)
    except (BenchError, can.CanError, ValueError, OSError) as exc:
        print(f"transp host: error: {exc}", file=sys.stderr)
        return 2
    if args.log is not None:
        host.save(args.log, counters)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
