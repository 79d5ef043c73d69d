"""The TRANSP plant: both legs of the wearer and the exoskeleton (:mod:`.leg`), moving as
:mod:`.motions` says (walking, or the step up/down test), stepped every millisecond (one
integration step: 0.5 ms steps give the same interaction torques within 0.02 N m RMS) against
the six motor drivers' current set-points; it publishes what each joint node's ADC sees (the
potentiometer, the strain-gauge bridge, the driver's current and speed monitors, on the ankle
nodes the insole's heel and toe FSRs, all in volts) and keeps its truth (the cuffs' torque
tau_HRI, the angles, the actuators' torque) for the scenario's measures.

    python -m firmware_emulators.plant.transp.plant --mode transparent --cadence 50.9 --truth t.npz

The drivers' set-points change once per control cycle, just after the nodes' ISRs; the plant
wakes 1 ms after each and computes the cycle on the set-points then (a zero-order hold of the
drives at 1 kHz, :mod:`firmware_emulators.plant.stepping`). Its sensors are published for the
nodes' ticks only (every instant a node converts at: the control ISR converts all channels, the
10 ms monitor frame reads those conversions), which keeps the kernel's signal traffic to one
update per value per cycle.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from pathlib import Path

from bench.bus.client.participant import Participant
from bench.errors import ConfigError
from bench.units import NS_PER_S
from firmware_emulators.plant.stepping import Truth, WindowedStepper, save_truth, serve_plant
from firmware_emulators.plant.transp import params as P
from firmware_emulators.plant.transp.leg import Leg
from firmware_emulators.plant.transp.motions import MOTIONS, motion

STEP_NS = 1_000_000
# the nodes' names as their signals carry them (HipLeft.pot, ...), as the network names them
LEGS = tuple(leg.title() for leg in P.LEGS)
JOINTS = tuple(joint.title() for joint in P.JOINTS)
RPM_PER_RAD_S = P.N * 60 / (2 * math.pi)  # the motor's speed for the joint's
TRUTH = ("q_h", "q_e", "hri", "sensor", "motor", "current")
MODES = ("exo-off", "transparent", "no-exo")
SENSOR_PINS = ("pot", "torque", "current_monitor", "speed_monitor")
# each node's signal names and each ankle's insole's, made once (a step publishes them)
SENSOR_NAMES = tuple(tuple(tuple(f"{joint}{leg}.{pin}" for pin in SENSOR_PINS)
                           for joint in JOINTS) for leg in LEGS)
INSOLES = tuple((f"Ankle{leg}.fsr_heel", f"Ankle{leg}.fsr_toe") for leg in LEGS)
POT_HALF_RANGE_DEG = P.POT_RANGE_DEG / 2
VOLTS_PER_KGF = P.ADC_FULL_SCALE_V / P.FSR_FULL_SCALE_KGF


class TranspPlant:
    """The physics, without the bus: ``advance`` one step, read ``sensors`` / ``truth``."""

    def __init__(self, mode: str, cadence: float | None = None, subject: int = 0,
                 seed: int = 1, motion_name: str = "walk", impedance: float = 1.0,
                 trial: str | None = None) -> None:
        """``trial`` names the walk's stride-to-stride draws (default: the condition's own);
        ``impedance`` scales the device's (tests: at 0 the worn leg walks free)."""
        if mode not in MODES:
            raise ConfigError(f"unknown TRANSP mode {mode!r}; known: {', '.join(MODES)}")
        if motion_name not in MOTIONS:
            raise ConfigError(f"unknown TRANSP motion {motion_name!r}; known: "
                              f"{', '.join(MOTIONS)}")
        cadence = P.cadence(mode, subject, seed) if cadence is None else cadence
        if not P.CADENCE_RANGE[0] <= cadence <= P.CADENCE_RANGE[1]:
            raise ConfigError(f"cadence {cadence:g} steps/min: give {P.CADENCE_RANGE[0]:g} .. "
                              f"{P.CADENCE_RANGE[1]:g}")
        self.subject = P.subject(subject, seed)
        self.motion = motion(motion_name, cadence, seed, self.subject,
                             f":{mode}" if trial is None else trial)
        self.t = 0.0
        self.motion.at(0.0)
        self.legs = [Leg(self.subject, self.motion.reference(k)[0], impedance) for k in range(2)]
        for leg in self.legs:
            leg.exo = mode != "no-exo"
            leg.worn = self.motion.worn
        self._truth = Truth(["t", "phase_left", "phase_right", "on_ground_left",
                             "on_ground_right", *(f"{leg_name}_{joint}_{what}".lower()
                                                  for leg_name in LEGS for joint in JOINTS
                                                  for what in TRUTH)])

    def advance(self, dt: float, inputs: Sequence[float]) -> None:
        """``inputs``: current set-point and enable of each node, left hip first."""
        for k, leg in enumerate(self.legs):
            currents = [inputs[6 * k + 2 * j] if inputs[6 * k + 2 * j + 1] > 0.5 else 0.0
                        for j in range(3)]
            leg.advance(dt, self.motion.reference(k), tuple(currents),  # type: ignore[arg-type]
                        True, self.motion.on_ground(k))
        self.t += dt
        self.motion.at(self.t)
        self._record()

    def _record(self) -> None:
        motion = self.motion
        values = [self.t, motion.phase(0), motion.phase(1), float(motion.on_ground(0)),
                  float(motion.on_ground(1))]
        for leg in self.legs:
            q_e = leg.q_e if leg.exo else leg.q_h
            for j in range(3):
                values += (leg.q_h[j], q_e[j], leg.hri[j], leg.sensor[j], leg.motor[j],
                           leg.current[j])
        self._truth.add(values)

    @property
    def truth(self) -> dict[str, list[float]]:
        """Each column of the truth, step by step."""
        return self._truth.as_columns()

    def sensors(self) -> dict[str, float]:
        out: dict[str, float] = {}
        volts = P.bipolar_volts
        for k, leg in enumerate(self.legs):
            for j, (pot, torque, current, speed_monitor) in enumerate(SENSOR_NAMES[k]):
                angle = leg.q_e[j] if leg.exo else leg.q_h[j]
                speed = leg.w_e[j] if leg.exo else 0.0
                out[pot] = volts(P.deg(angle), POT_HALF_RANGE_DEG)
                out[torque] = volts(leg.sensor[j], P.TORQUE_RANGE_NM)
                out[current] = volts(leg.current[j], P.CURRENT_MONITOR_A)
                out[speed_monitor] = volts(speed * RPM_PER_RAD_S, P.SPEED_MONITOR_RPM)
            heel, toe = self.motion.insole_kgf(k, self.subject.mass_kg)
            heel_name, toe_name = INSOLES[k]
            out[heel_name] = min(P.ADC_FULL_SCALE_V, heel * VOLTS_PER_KGF)
            out[toe_name] = min(P.ADC_FULL_SCALE_V, toe * VOLTS_PER_KGF)
        return out

    def save_truth(self, path: Path, until_s: float | None = None) -> None:
        save_truth(self.truth, path, until_s)


def inputs() -> list[str]:
    return [f"{joint}{leg}.{pin}" for leg in LEGS for joint in JOINTS
            for pin in ("current_set", "enable")]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mode", required=True, choices=MODES)
    parser.add_argument("--motion", default="walk", choices=MOTIONS)
    parser.add_argument("--cadence", type=float, help="steps/min (default: the condition's, "
                        "from the paper, for the subject)")
    parser.add_argument("--subject", type=int, default=0, help="0: the mean subject")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--period-us", type=int, default=2000, help="the nodes' control cycle")
    parser.add_argument("--truth", type=Path, help="write the plant's truth here (.npz)")
    parser.add_argument("--name", default="plant")
    parser.add_argument("--socket")
    args = parser.parse_args(argv)
    cycle = args.period_us // (STEP_NS // 1000)

    def make() -> TranspPlant:
        if args.period_us % (STEP_NS // 1000) or not 1000 <= args.period_us <= 10_000:
            raise ConfigError(f"control period {args.period_us} us: the plant steps every "
                              "1 ms; give a whole number of ms from 1 to 10")
        return TranspPlant(args.mode, args.cadence, args.subject, args.seed, args.motion)

    def start(node: Participant, plant: TranspPlant) -> None:
        WindowedStepper(node, inputs(), lambda values: plant.advance(STEP_NS / NS_PER_S, values),
                        plant.sensors, STEP_NS, cycle, (1 % cycle,), (0,)).start()

    return serve_plant(args.name, args.socket, make, start, args.truth)


if __name__ == "__main__":
    raise SystemExit(main())
