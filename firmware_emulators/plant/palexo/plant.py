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

from bench.bus.client.participant import Participant
from bench.errors import ConfigError
from bench.units import NS_PER_S
from firmware_emulators.plant.palexo import physics
from firmware_emulators.plant.palexo.motions import MOTIONS
from firmware_emulators.plant.stepping import WindowedStepper, save_truth, serve_plant

STEP_NS = 1_000_000
# The far end's compliance per motion (N/m, N s/m): a hand, a strapped foot, the harness; for
# the identification the SEM's end is free: 1 N s/m of drag (0.5 N at 3000 r/min).
COMPLIANCE = {"friction": (3000.0, 150.0), "identify": (0.0, 1.0), "swing": (3000.0, 150.0),
              "squat": (30000.0, 1500.0), "walk": (10000.0, 500.0)}


class PalexoPlant:
    """The physics (:mod:`physics`), without the bus: ``advance`` one step, read
    ``sensors``/``truth``."""

    def __init__(self, motion: str, load_kg: float = 0.0) -> None:
        if motion not in MOTIONS:
            raise ConfigError(f"unknown motion {motion!r}; known: {', '.join(MOTIONS)}")
        self.motion, self.load = motion, load_kg
        stiffness, damping = COMPLIANCE[motion]
        self.model = physics.Plant(MOTIONS.index(motion), load_kg, stiffness, damping)
        self._rows: list[tuple[float, ...]] = []

    @property
    def t(self) -> float:
        return self.model.t

    def advance(self, dt: float, currents: Sequence[float]) -> None:
        self._rows.append(self.model.advance(dt, currents))

    def sensors(self) -> dict[str, float]:
        """What each board's pins see now."""
        return dict(zip(physics.SENSORS, self.model.sensors(), strict=True))

    @property
    def truth(self) -> dict[str, list[float]]:
        columns = zip(*self._rows, strict=True) if self._rows else ((),) * len(physics.TRUTH)
        return {key: list(column) for key, column in zip(physics.TRUTH, columns, strict=True)}

    def save_truth(self, path: Path, until_s: float | None = None) -> None:
        save_truth(self.truth, path, until_s)


def serve(node: Participant, plant: PalexoPlant, cycle: int = 1,
          wakes: Sequence[int] = (0,)) -> WindowedStepper:
    """Step ``plant`` every millisecond of bus time: the currents commanded at ``t`` drive it
    over ``[t, t + 1 ms)``; what its sensors show at ``t + 1 ms`` is published for that
    instant. With a ``cycle`` of several steps it wakes only at the ``wakes`` steps of each
    cycle and computes the steps in between ahead (:mod:`firmware_emulators.plant.stepping`)."""
    stepper = WindowedStepper(
        node, [f"{motor}.current_cmd" for motor in physics.MOTORS],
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
    parser.add_argument("--motion", required=True, choices=sorted(MOTIONS))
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
