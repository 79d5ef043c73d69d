"""The TRANSP friction identification, as a python-can program: the host drives every joint
of the exoskeleton on its test stand (no wearer) along position ramps at constant speeds, and
keeps, per joint, speed and direction, the mean of what the node and its driver report:

    friction = motor torque (the driver's current monitor x k_t x N) - sensor torque

At constant speed the actuator's inertia does no work on average and the strain gauges read exactly
what the actuator applies to its link (the links' gravity and inertia included), so their difference
is the actuator's friction: Eq. 7 at that speed, measured only through what the sensors and drivers
report (``transp-friction`` fits it, :mod:`bench.systems.transp.friction_fit`).

    python -m bench.systems.transp.identify --interface simcan --channel transp \\
        --bus-kwarg timed=true --out friction.npz

Each segment ramps the angle reference at the speed for ``SEGMENT_S`` (the speed's sign
alternating, so every joint returns where it started) under a PID on the angle; the mean is
taken over the segment's second half, once the loop has settled onto the ramp. The speed used
for the fit is the ramp's: the loop's integral holds the tracking error constant, so the joint
moves at the ramp's speed on average (the measured mean speed is kept beside it).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import can
import numpy as np

from bench.contract.e2e import protect, valid_checksum
from bench.errors import BenchError, ConfigError
from bench.systems.transp.control import CURRENT_LIMIT_A, TORQUE_CONSTANT_NM_PER_A, N
from bench.systems.transp.host import bus_kwargs
from bench.user_files import output_file
from firmware_emulators.firmware.transp.network import JOINTS, LEGS, NODES, database

SPEEDS_RAD_S = (0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0)  # 9 speeds over 0..1 rad/s
SEGMENT_S = 1.0
SETTLE_S = 0.5  # start on a still stand
KP, KI, KD = 300.0, 3000.0, 15.0  # N m/rad, N m/(rad s), N m s/rad (the bench's choice)


def schedule() -> list[tuple[float, float, float]]:
    """(start, end, speed) of every segment: each speed forward, then back."""
    out, t = [], SETTLE_S
    for speed in SPEEDS_RAD_S:
        for sign in (1.0, -1.0):
            out.append((t, t + SEGMENT_S, sign * speed))
            t += SEGMENT_S
    return out


class Identifier:
    """One PID per joint on a ramping angle reference, and the segment means."""

    def __init__(self, dt: float) -> None:
        self.db = database()
        self.dt = dt
        self.segments = schedule()
        self.start: dict[str, float] = {}
        self.integral = {node: 0.0 for node in NODES}
        self.previous: dict[str, float] = {}
        self.sums: dict[tuple[str, int], list[float]] = {}  # sensor sum, n, angle first/last
        self.motor: dict[tuple[str, int], list[float]] = {}  # current monitor sum, n
        self.commands = [self.db.get_message_by_name(f"CurrentCommand_{leg}") for leg in LEGS]
        self.counter = 0

    def segment(self, t: float) -> int | None:
        for k, (start, end, _) in enumerate(self.segments):
            if start <= t < end:
                return k
        return None

    def reference(self, node: str, t: float) -> tuple[float, float]:
        """The angle reference (rad) and its speed at ``t``."""
        angle = self.start[node]
        for start, end, speed in self.segments:
            if t <= start:
                break
            angle += speed * (min(t, end) - start)
            if t < end:
                return angle, speed
        return angle, 0.0

    def measuring(self, t: float) -> int | None:
        k = self.segment(t)
        if k is None:
            return None
        start, end, _ = self.segments[k]
        return k if t >= start + (end - start) / 2 else None

    def on_joint(self, node: str, sample: dict[str, float], t: float) -> float:
        """One node's cycle: its current command."""
        angle = math.radians(sample["Angle"])
        self.start.setdefault(node, angle)
        target, speed = self.reference(node, t)
        rate = 0.0 if node not in self.previous else (angle - self.previous[node]) / self.dt
        self.previous[node] = angle
        error = target - angle
        self.integral[node] += error * self.dt
        torque = KP * error + KI * self.integral[node] + KD * (speed - rate)
        k = self.measuring(t)
        if k is not None:
            entry = self.sums.setdefault((node, k), [0.0, 0.0, angle, angle, t, t])
            entry[0] += sample["SensorTorque"]
            entry[1] += 1
            entry[3], entry[5] = angle, t
        limit = CURRENT_LIMIT_A
        return max(-limit, min(limit, torque / (TORQUE_CONSTANT_NM_PER_A * N)))

    def on_drive(self, node: str, sample: dict[str, float], t: float) -> None:
        k = self.measuring(t)
        if k is not None:
            entry = self.motor.setdefault((node, k), [0.0, 0.0])
            entry[0] += sample["MotorCurrent"] * TORQUE_CONSTANT_NM_PER_A * N
            entry[1] += 1

    def command_frames(self, currents: dict[str, float]) -> list[can.Message]:
        out = []
        for leg, spec in zip(LEGS, self.commands, strict=True):
            signals: dict[str, float] = {f"{j}Current": currents.get(f"{j}{leg}", 0.0)
                                         for j in JOINTS}
            signals["Enable"] = 1
            out.append(can.Message(arbitration_id=spec.frame_id, is_extended_id=False,
                                   data=protect(spec, signals, self.counter)))
        self.counter += 1
        return out

    def results(self) -> dict[str, np.ndarray]:
        rows = []
        for (node, k), (sensor, n, first, last, t0, t1) in sorted(self.sums.items()):
            motor = self.motor.get((node, k))
            if not n or not motor or not motor[1] or t1 <= t0:
                continue
            rows.append((NODES.index(node), self.segments[k][2], motor[0] / motor[1] - sensor / n,
                         (last - first) / (t1 - t0)))
        table = np.array(rows, dtype=float).reshape(-1, 4)
        return {"node": table[:, 0], "speed": table[:, 1], "friction": table[:, 2],
                "measured_speed": table[:, 3], "nodes": np.array(NODES)}

    @property
    def end_s(self) -> float:
        return self.segments[-1][1]


def run(bus: can.BusABC, ident: Identifier) -> None:
    specs: dict[int, tuple[str, str, Any]] = {}
    for node in NODES:
        for kind in ("Joint", "Drive"):
            spec = ident.db.get_message_by_name(f"{kind}_{node}")
            specs[spec.frame_id] = (node, kind, spec)
    bus.set_filters([{"can_id": i, "can_mask": 0x7FF} for i in sorted(specs)])
    currents: dict[str, float] = {}
    seen: set[str] = set()
    try:
        while True:
            msg = bus.recv(20 * ident.dt)
            if msg is None or msg.arbitration_id not in specs:
                continue
            node, kind, spec = specs[msg.arbitration_id]
            if not valid_checksum(spec, bytes(msg.data)):
                continue
            sample = spec.decode(bytes(msg.data), decode_choices=False)
            if kind == "Drive":
                ident.on_drive(node, sample, msg.timestamp)
                continue
            currents[node] = ident.on_joint(node, sample, msg.timestamp)
            seen.add(node)
            if len(seen) == len(NODES):
                seen.clear()
                for command in ident.command_frames(currents):
                    bus.send(command, timeout=ident.dt)
                if msg.timestamp >= ident.end_s:
                    return
    except can.CanOperationError:
        if not getattr(bus, "ended", None):
            raise


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--interface", default="simcan")
    parser.add_argument("--channel", default="transp")
    parser.add_argument("--bus-kwarg", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--socket", help="simcan: the kernel's socket")
    parser.add_argument("--rate", type=float, default=500.0, help="the nodes' rate, Hz")
    parser.add_argument("--out", type=Path, required=True, help="the segment means (.npz)")
    args = parser.parse_args(argv)
    try:
        output_file(args.out, "--out")  # before the run, not after it
        kwargs = bus_kwargs(args.bus_kwarg, args.interface, args.socket)
        if not 50 <= args.rate <= 2000:
            raise ConfigError(f"--rate {args.rate:g}: give 50 .. 2000 Hz")
        ident = Identifier(1.0 / args.rate)
        with can.Bus(interface=args.interface, channel=args.channel, name="Host",
                     **kwargs) as bus:
            run(bus, ident)
    except (BenchError, can.CanError, ValueError, OSError) as exc:
        print(f"transp identify: error: {exc}", file=sys.stderr)
        return 2
    np.savez(args.out, **ident.results())  # type: ignore[arg-type]
    return 0


def duration_s() -> float:
    """The bus time the whole schedule needs, with a little to spare for the last frames."""
    return schedule()[-1][1] + 0.1


if __name__ == "__main__":
    raise SystemExit(main())
