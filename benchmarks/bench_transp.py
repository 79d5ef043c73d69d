"""Real-time factor of the TRANSP network (six joint nodes, the plant, the host controller as
a timed python-can program; one CAN line) in virtual time, next to the PALExo swing network
run in the same script.

    python benchmarks/bench_transp.py --duration 6 --repeat 3

Per network: the factor while bus time runs (the kernel's own wall clock; start-up and ending
excluded), its median over the repeats, and the TRANSP/PALExo ratio of those medians. The
TRANSP host is run both ways it can be woken (once per cycle, by its last Joint frame, the
default; and by every frame it accepts) to show what that choice buys.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from bench.systems.palexo.system import Setup, run_network
from bench.systems.transp.system import TranspSetup, run_transp


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    setups = {"transp-walk transparent": TranspSetup("transparent", duration_s=args.duration),
              "transp-walk exo-off": TranspSetup("exo-off", duration_s=args.duration),
              "transp, host woken by every frame": TranspSetup(
                  "transparent", duration_s=args.duration, wake_on_last=False)}
    factors: dict[str, list[float]] = {name: [] for name in [*setups, "palexo-swing"]}
    for _ in range(args.repeat):
        for name, runs in factors.items():
            with tempfile.TemporaryDirectory() as tmp:
                if name == "palexo-swing":
                    run = run_network(Setup("swing", "swing_following",
                                            duration_s=args.duration), Path(tmp))
                    runs.append(run.realtime_factor)
                else:
                    runs.append(run_transp(setups[name], Path(tmp)).realtime_factor)
    medians = {name: statistics.median(values) for name, values in factors.items()}
    for name, values in factors.items():
        print(f"{name:36s} real-time factor median {medians[name]:.2f}x "
              f"(runs: {', '.join(f'{v:.2f}' for v in values)})")
    first = "transp-walk transparent"
    print(f"{first} / palexo-swing: {medians[first] / medians['palexo-swing']:.2f}")
    print(f"woken once per cycle / by every frame: "
          f"{medians[first] / medians['transp, host woken by every frame']:.2f}")


if __name__ == "__main__":
    main()
