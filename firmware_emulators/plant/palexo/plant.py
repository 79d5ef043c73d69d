"""The PALExo plant: four chains, the wearer's motion, the upper body and its load, the weight
scale and the pressure insole, stepped every millisecond against the motor drivers' current
commands; it publishes what the sensors see (encoder angles, rheostat volts, switches, rod
position/speed/current) as I/O signals and keeps its truth for the scenario's measurements.

    python -m firmware_emulators.plant.palexo.plant --motion squat --load 25 --truth t.npz
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from bench.bus.client.participant import Participant
from bench.errors import ConfigError
from bench.units import NS_PER_S
from firmware_emulators.plant.palexo import geometry
from firmware_emulators.plant.palexo import params as P
from firmware_emulators.plant.palexo.chain import SUBSTEP, Chain
from firmware_emulators.plant.palexo.motions import BY_NAME, Pose
from firmware_emulators.plant.stepping import WindowedStepper, save_truth, serve_plant

STEP_NS = 1_000_000
MOTORS = ("MotorL1", "MotorL2", "MotorR1", "MotorR2")  # left front/rear, right front/rear
JOINTS = ("hip", "abduction", "knee", "ankle")
ADC_FULL_SCALE = 3.0
RIG_CENTRE = 0.1  # m, the friction rig's mid-stroke
IDENTIFY_START = 0.02  # m: the identification's strokes go out from near the retracted end
# The far end's compliance per motion (N/m, N s/m): a hand, a strapped foot, the harness; for
# the identification the SEM's end is free: 1 N s/m of drag (0.5 N at 3000 r/min).
COMPLIANCE = {"friction": (3000.0, 150.0), "identify": (0.0, 1.0), "swing": (3000.0, 150.0),
              "squat": (30000.0, 1500.0), "walk": (10000.0, 500.0)}


def rheostat_volts(compression: float) -> float:
    """The slide rheostat: +-RHEOSTAT_RANGE of SEM deflection over 0..3 V, 1.5 V relaxed."""
    ratio = 0.5 + compression / (2 * P.RHEOSTAT_RANGE)
    return ADC_FULL_SCALE * min(1.0, max(0.0, ratio))


class PalexoPlant:
    """The physics, without the bus: ``advance`` one step, read ``sensors``/``truth``."""

    def __init__(self, motion: str, load_kg: float = 0.0) -> None:
        if motion not in BY_NAME:
            raise ConfigError(f"unknown motion {motion!r}; known: {', '.join(BY_NAME)}")
        self.motion, self.pose_at, self.load = motion, BY_NAME[motion], load_kg
        stiffness, damping = COMPLIANCE[motion]
        self.t = 0.0
        pose = self.pose_at(0.0)
        rig = motion in ("friction", "identify")
        self.chains = [Chain(name, gas_spring=not rig, far_stiffness=stiffness,
                             far_damping=damping) for name in MOTORS]
        self._pose, self._spaces = pose, self.spaces(pose)  # at self.t: computed once a step
        for chain, (space, _) in zip(self.chains, self._spaces, strict=True):
            chain.x = space
        self.truth: dict[str, list[float]] = {k: [] for k in (
            "t", "human_force", "scale_kg", "right_foot_kg", "left_on_ground",
            "right_on_ground", *(f"{m}.sem_force" for m in MOTORS),
            *(f"{side}.{joint}" for side in ("left", "right") for joint in JOINTS))}

    def spaces(self, pose: Pose) -> list[tuple[float, float]]:
        """(relaxed extension, inclination) per chain at ``pose``."""
        if self.motion == "friction":  # the rig: the left front chain, its SEM end in a hand
            return [(RIG_CENTRE + pose.hand, 0.0)] + [(RIG_CENTRE, 0.0)] * 3
        if self.motion == "identify":  # the rig, the SEM's end free
            return [(IDENTIFY_START, 0.0)] + [(RIG_CENTRE, 0.0)] * 3
        out = []
        for leg in (pose.left, pose.right):
            out += geometry.chains(leg.hip, leg.knee, leg.ankle)
        return out

    def advance(self, dt: float, currents: Sequence[float]) -> None:
        t0 = self.t
        steps = max(1, round(dt / SUBSTEP))
        h = dt / steps
        poses = [self.pose_at(t0 + i * h if i < steps else t0 + dt) for i in range(1, steps + 1)]
        spaces = [self._spaces, *(self.spaces(pose) for pose in poses)]
        for index, (chain, current) in enumerate(zip(self.chains, currents, strict=True)):
            chain.advance(h, current, [step[index][0] for step in spaces])
        self.t = t0 + dt
        self._pose, self._spaces = poses[-1], spaces[-1]
        self._record()

    def _record(self) -> None:
        pose, spaces = self._pose, self._spaces
        forces = [c.sem_force(s) for c, (s, _) in zip(self.chains, spaces, strict=True)]
        support = 0.0
        for n, leg in enumerate((pose.left, pose.left, pose.right, pose.right)):
            if leg.on_ground and self.motion in ("squat", "walk"):
                support += forces[n] * np.cos(spaces[n][1])
        upper = P.EXO_UPPER_MASS + self.load
        human = upper * (P.G + pose.upper_accel) - support
        on_feet = P.WEARER_MASS * (P.G + pose.upper_accel) + human
        right = 1.0 if not pose.left.on_ground else 0.0 if not pose.right.on_ground else 0.5
        values = (self.t, human, on_feet / P.G, on_feet * right / P.G,
                  float(pose.left.on_ground), float(pose.right.on_ground), *forces,
                  *(getattr(leg, joint) for leg in (pose.left, pose.right) for joint in JOINTS))
        for key, value in zip(self.truth, values, strict=True):
            self.truth[key].append(float(value))

    def sensors(self) -> dict[str, float]:
        """What each board's pins see now."""
        pose, spaces = self._pose, self._spaces
        out: dict[str, float] = {}
        for chain in self.chains:
            out[f"{chain.name}.position"] = chain.x
            out[f"{chain.name}.speed"] = chain.v
            out[f"{chain.name}.current"] = chain.current
        for side, leg, pair in (("L", pose.left, self.chains[:2]),
                                ("R", pose.right, self.chains[2:])):
            for k, chain in enumerate(pair, start=1):
                space = spaces[self.chains.index(chain)][0]
                out[f"Info{side}.sem{k}"] = rheostat_volts(chain.x - chain.far_end(space))
            out[f"Info{side}.wearer_on_shoe"] = 1.0
            out[f"Info{side}.shoe_on_ground"] = float(leg.on_ground)
            for k, joint in enumerate(JOINTS, start=1):
                out[f"Angle{side}{k}.angle0"] = getattr(leg, joint)
        out["AngleBack.angle0"] = pose.back
        return out

    def save_truth(self, path: Path, until_s: float | None = None) -> None:
        save_truth(self.truth, path, until_s)


def serve(node: Participant, plant: PalexoPlant, cycle: int = 1,
          wakes: Sequence[int] = (0,)) -> WindowedStepper:
    """Step ``plant`` every millisecond of bus time: the currents commanded at ``t`` drive it
    over ``[t, t + 1 ms)``; what its sensors show at ``t + 1 ms`` is published for that
    instant. With a ``cycle`` of several steps it wakes only at the ``wakes`` steps of each
    cycle and computes the steps in between ahead (:mod:`firmware_emulators.plant.stepping`)."""
    stepper = WindowedStepper(
        node, [f"{motor}.current_cmd" for motor in MOTORS],
        lambda currents: plant.advance(STEP_NS / NS_PER_S, currents), plant.sensors, STEP_NS,
        cycle, wakes)
    stepper.start()
    return stepper


def wake_steps(text: str) -> list[int]:
    try:
        return [int(part) for part in text.split(",")]
    except ValueError:
        raise ConfigError(f"--wake-at {text!r}: give step numbers, e.g. 0,3") from None


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--motion", required=True, choices=sorted(BY_NAME))
    parser.add_argument("--load", type=float, default=0.0, help="kg on the back")
    parser.add_argument("--truth", type=Path, help="write the plant's truth here (.npz)")
    parser.add_argument("--cycle", type=int, default=1, metavar="STEPS",
                        help="the control cycle in steps (1: woken every step)")
    parser.add_argument("--wake-at", default="0", metavar="STEP[,STEP...]",
                        help="the steps of each cycle the plant wakes at")
    parser.add_argument("--name", default="plant")
    parser.add_argument("--socket")
    args = parser.parse_args(argv)
    return serve_plant(args.name, args.socket, lambda: PalexoPlant(args.motion, args.load),
                       lambda node, plant: serve(node, plant, args.cycle,
                                                 wake_steps(args.wake_at)), args.truth)


if __name__ == "__main__":
    raise SystemExit(main())
