"""Real-time factor of the KNEE network (main controller, EHA node, plant, host; one CAN line
and the GUI link) in virtual time, next to the PALExo swing network run in the same script.

    python benchmarks/bench_knee.py --duration 6 --repeat 3

Per network: the factor while bus time runs (the kernel's own wall clock; start-up and ending
excluded), its median over the repeats, and the KNEE/PALExo ratio of those medians.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from bench.systems.knee.system import KneeSetup, run_knee
from bench.systems.palexo.system import Setup, run_network


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    factors: dict[str, list[float]] = {"knee-walk": [], "knee-sit-to-stand": [],
                                       "palexo-swing": []}
    for _ in range(args.repeat):
        for name, runs in factors.items():
            with tempfile.TemporaryDirectory() as tmp:
                if name == "palexo-swing":
                    run = run_network(Setup("swing", "swing_following",
                                            duration_s=args.duration), Path(tmp))
                else:
                    run = run_knee(KneeSetup(name.removeprefix("knee-"),
                                             duration_s=args.duration), Path(tmp))
            runs.append(run.realtime_factor)
    medians = {name: statistics.median(values) for name, values in factors.items()}
    for name, values in factors.items():
        print(f"{name:20s} real-time factor median {medians[name]:.2f}x "
              f"(runs: {', '.join(f'{v:.2f}' for v in values)})")
    print(f"knee-walk / palexo-swing: {medians['knee-walk'] / medians['palexo-swing']:.2f}")


if __name__ == "__main__":
    main()
