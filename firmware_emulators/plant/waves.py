"""A test plant: for each board, a voltage and an angle that follow seeded sine waves.

It publishes ``<board>.adc0`` (volts, 1.5 +- 1.2 V) and ``<board>.angle0`` (degrees,
+-40 deg) every ``1 / rate`` seconds, each value computed one step ahead and published for the
instant it is valid, so a board sampling at ``t`` reads the plant's value for ``t`` exactly
(sample-and-hold between steps)::

    python -m firmware_emulators.plant.waves --boards node-00,node-01 --rate-hz 1000
"""

from __future__ import annotations

import argparse
import math
import random
from collections.abc import Sequence

from bench.bus.client.participant import Participant
from bench.bus.client.serve import serve
from bench.units import NS_PER_S as NS


def volts(t_ns: int, phase: float) -> float:
    return 1.5 + 1.2 * math.sin(2 * math.pi * 0.5 * t_ns / NS + phase)


def degrees(t_ns: int, phase: float) -> float:
    return 40.0 * math.sin(2 * math.pi * 0.5 * t_ns / NS + phase)


def phases(boards: Sequence[str], seed: int) -> dict[str, float]:
    return {name: random.Random(f"{seed}:{name}").uniform(0, 2 * math.pi) for name in boards}


def start_waves(plant: Participant, boards: Sequence[str], rate_hz: int, seed: int) -> None:
    step = NS // rate_hz
    outputs = [(plant.signal_out(f"{name}.adc0"), plant.signal_out(f"{name}.angle0"), phase)
               for name, phase in phases(boards, seed).items()]

    def publish(at: int) -> None:
        for adc, angle, phase in outputs:
            adc.publish(volts(at, phase), at_ns=at)
            angle.publish(degrees(at, phase), at_ns=at)

    publish(0)
    plant.call_every(step, lambda: publish(plant.now + step), first_ns=0)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--boards", required=True, help="comma-separated board names")
    parser.add_argument("--rate-hz", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--name", default="plant")
    parser.add_argument("--socket")
    args = parser.parse_args(argv)
    return serve(args.name, args.socket, lambda plant, _: start_waves(
        plant, args.boards.split(","), args.rate_hz, args.seed), f"plant {args.name}")


if __name__ == "__main__":
    raise SystemExit(main())
