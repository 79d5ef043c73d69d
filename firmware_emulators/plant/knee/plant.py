"""The KNEE plant: the wearer's motion, the pressure insoles and the knee's EHA, stepped every
millisecond against the EHA node's motor speed command; it publishes what the sensors see
(hip and knee encoder angles, the six load cells' volts, the LVDT's and the pressure
transducer's volts, the motor's speed) and keeps its truth for the scenario's measures.

    python -m firmware_emulators.plant.knee.plant --motion walk --cadence 90 --truth t.npz
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from bench.bus.client.participant import Participant
from bench.units import NS_PER_S
from firmware_emulators.plant.knee import geometry
from firmware_emulators.plant.knee import params as P
from firmware_emulators.plant.knee.hydraulics import Eha
from firmware_emulators.plant.knee.motions import motion
from firmware_emulators.plant.stepping import Truth, WindowedStepper, save_truth, serve_plant

STEP_NS = 1_000_000
CELLS = ("heel", "meta", "toe")
MAIN, EHA = "Main", "Eha"
SPEED_COMMAND = f"{EHA}.speed_cmd"
# what the sensors publish (made once: a step publishes each)
HIP_LEFT, HIP_RIGHT, KNEE = f"{MAIN}.hip_left", f"{MAIN}.hip_right", f"{MAIN}.knee"
CELL_SIGNALS = tuple(tuple(f"{MAIN}.{side}_{cell}" for cell in CELLS)
                     for side in ("left", "right"))
LVDT, PRESSURE, MOTOR_RPM = f"{EHA}.lvdt", f"{EHA}.pressure", f"{EHA}.motor_rpm"


class KneePlant:
    """The physics, without the bus: ``advance`` one step, read ``sensors`` / ``truth``."""

    def __init__(self, motion_name: str, cadence: float = 90.0, step_length_m: float = 0.7,
                 seed: int = 1) -> None:
        self.motion = motion(motion_name, cadence, step_length_m, seed)
        self.t = 0.0
        self.legs = self.motion.at(0.0)
        self._wearer = self._wearer_stroke_m()
        self.eha = Eha(self._wearer)
        self._truth = Truth(("t", "left_stance", "right_stance", "hip_left", "hip_right",
                             "wearer_knee", "exo_knee", "stroke_mm", "wearer_stroke_mm",
                             "motor_rpm", "pressure_bar", "speed_cmd_rpm"))

    def _wearer_stroke_m(self) -> float:
        return min(P.STROKE_MM, max(0.0, geometry.stroke_mm(self.legs[0].knee))) / 1000

    def advance(self, dt: float, speed_cmd_rpm: float) -> None:
        self.t += dt
        self.legs = self.motion.at(self.t)
        wearer = self._wearer_stroke_m()
        self.eha.advance(dt, speed_cmd_rpm, wearer, (wearer - self._wearer) / dt)
        self._wearer = wearer
        left, right = self.legs
        values = (self.t, float(left.stance), float(right.stance), left.hip, right.hip,
                  left.knee, geometry.knee_deg(self.eha.x * 1000), self.eha.x * 1000,
                  wearer * 1000, self.eha.rpm, self.eha.pressure_bar, speed_cmd_rpm)
        self._truth.add(values)

    @property
    def truth(self) -> dict[str, list[float]]:
        """Each column of the truth, step by step."""
        return self._truth.as_columns()

    def sensors(self) -> dict[str, float]:
        left, right = self.legs
        out = {HIP_LEFT: left.hip, HIP_RIGHT: right.hip,
               KNEE: geometry.knee_deg(self.eha.x * 1000)}
        for names, leg in zip(CELL_SIGNALS, self.legs, strict=True):
            for name, kgf in zip(names, leg.cells_kgf, strict=True):
                out[name] = P.kgf_to_volts(kgf)
        out[LVDT] = self.eha.x * 1000 * P.LVDT_V_PER_MM
        out[PRESSURE] = P.pressure_volts(self.eha.pressure_bar)
        out[MOTOR_RPM] = self.eha.rpm
        return out

    def save_truth(self, path: Path, until_s: float | None = None) -> None:
        save_truth(self.truth, path, until_s)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--motion", required=True, choices=("walk", "sit-to-stand"))
    parser.add_argument("--cadence", type=float, default=90.0, help="steps per minute")
    parser.add_argument("--step-length", type=float, default=0.7, help="m")
    parser.add_argument("--seed", type=int, default=1, help="the wearer's variability")
    parser.add_argument("--truth", type=Path, help="write the plant's truth here (.npz)")
    parser.add_argument("--name", default="plant")
    parser.add_argument("--socket")
    args = parser.parse_args(argv)

    def start(node: Participant, plant: KneePlant) -> None:
        WindowedStepper(node, [SPEED_COMMAND],
                        lambda inputs: plant.advance(STEP_NS / NS_PER_S, inputs[0]),
                        plant.sensors, STEP_NS).start()

    return serve_plant(args.name, args.socket, lambda: KneePlant(
        args.motion, args.cadence, args.step_length, args.seed), start, args.truth)


if __name__ == "__main__":
    raise SystemExit(main())
