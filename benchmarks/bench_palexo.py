"""Real-time factor of the full PALExo network (16 boards, plant, host, two lines) per
scenario, in virtual time, next to the 16-node demo network run in the same script (the same
process count without the firmware, the plant and the second line).

    python benchmarks/bench_palexo.py --duration 6 --repeat 3

Two factors per scenario: while bus time runs (the kernel's own wall clock, from the start of
bus time to the end time: start-up and ending excluded), and for the whole run, the 19
processes' start-up and ending included, which is how the demo's factor counts (the ratio uses
that one).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from bench.demo import run_demo
from bench.systems.palexo.system import Setup, run_network

SETUPS = {
    "palexo-swing": Setup("swing", "swing_following"),
    "palexo-friction": Setup("friction", "friction_test", "pid"),
    "palexo-squat --load 66": Setup("squat", "squat", load=66.0),
    "palexo-walk --load 25": Setup("walk", "walk", load=25.0),
}


# (on one CPU, plant woken once a cycle): the default (None: one CPU in virtual time), each
# choice it was measured against, and both undone
VARIANTS = {"default": (None, True), "spread over the CPUs": (False, True),
            "plant woken every 1 ms step": (None, False),
            "spread, plant every step": (False, False)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    demo = []
    for _ in range(args.repeat):
        run = run_demo(16, args.duration)
        demo.append(args.duration / run.wall_s)
    demo_rt = statistics.median(demo)
    print(f"{'demo network, 16 nodes, 1 line':32s} {demo_rt:6.2f}x real time incl. start-up "
          "(reference)")
    for name, setup in SETUPS.items():
        factors: dict[str, list[float]] = {variant: [] for variant in VARIANTS}
        totals, startups, trips, trip_us = [], [], [], []
        for _ in range(args.repeat):  # the variants in turn, so machine noise hits them alike
            for variant, (pin, windowed) in VARIANTS.items():
                with tempfile.TemporaryDirectory() as tmp:
                    run = run_network(Setup(**{**setup.__dict__, "duration_s": args.duration,
                                               "plant_windowed": windowed}), Path(tmp), pin=pin)
                factors[variant].append(run.realtime_factor)
                if variant == "default":
                    totals.append(args.duration / (run.wall_s + run.startup_s))
                    startups.append(run.startup_s)
                    trips.append(run.kernel["wake_instants"] / args.duration)
                    trip_us.append(run.running_s / run.kernel["wake_instants"] * 1e6)
        rt = {variant: statistics.median(values) for variant, values in factors.items()}
        total = statistics.median(totals)
        print(f"{name:32s} {rt['default']:6.2f}x real time running, {total:5.2f}x incl. "
              f"start-up ({total / demo_rt:4.2f} of the demo's); start-up "
              f"{statistics.median(startups):.1f} s (median of {args.repeat})")
        print(f"{'':32s} {statistics.median(trips):6.0f} round trips a bus second, "
              f"{statistics.median(trip_us):5.0f} us of wall time each")
        for variant in VARIANTS:
            if variant != "default":
                print(f"{'':32s} {rt[variant]:6.2f}x {variant} "
                      f"(default / this: {rt['default'] / rt[variant]:4.2f})")

if __name__ == "__main__":
    main()
