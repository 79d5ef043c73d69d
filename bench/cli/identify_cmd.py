"""``hil-bench identify-friction DATA.csv``: fit Eq. 36 to (speed r/min, mean torque) rows.

``--write-sample FILE`` writes a data file to try it on: the paper's experiment in numbers
(50 constant speeds over -3000..3000 r/min, the mean torque per speed from Eq. 42 plus
Gaussian noise of 2 torque units), so the fit should find Eq. 42 again. It is the model's
numbers, not a measurement."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from bench.errors import ConfigError
from bench.user_files import input_file, output_file


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("identify-friction",
                                 help="fit the asymmetric Stribeck friction model to a CSV")
    parser.add_argument("data", type=Path, nargs="?",
                        help="CSV rows 'speed, torque': the motor's constant speed in r/min "
                             "(positive: the cylinder extends) and the mean motor torque at "
                             "it in the drivers' torque units (the paper's Eq. 42 unit); the "
                             "torque has the sign of the speed; a header row is skipped")
    parser.add_argument("--write-sample", type=Path, metavar="FILE.csv",
                        help="write a sample data file (Eq. 42 plus noise) and exit")
    parser.add_argument("--method", choices=("lsq", "ga", "both"), default="lsq",
                        help="SciPy's bounded least squares, the paper's genetic algorithm, "
                             "or both side by side")
    parser.add_argument("--population", type=int, default=200,
                        help="genetic algorithm: individuals per generation")
    parser.add_argument("--generations", type=int, default=400,
                        help="genetic algorithm: generations")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the genetic algorithm and of the multi-start points")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from rich.table import Table

    from bench.console import console
    from bench.systems.palexo.friction_fit import identify, read_csv
    from firmware_emulators.stribeck import PAPER_FRICTION

    if args.write_sample is not None:
        return write_sample(args.write_sample, args.seed)
    if args.data is None:
        raise ConfigError("give a data file (or --write-sample FILE.csv to make one)")
    input_file(args.data, "data file")
    if args.population < 2 or args.generations < 1:
        raise ConfigError("--population must be >= 2 and --generations >= 1")
    speed, torque = read_csv(args.data)
    methods = ("lsq", "ga") if args.method == "both" else (args.method,)
    fits = [identify(speed, torque, m, args.population, args.generations, args.seed)
            for m in methods]
    table = Table(title=f"Eq. 36 fitted to {args.data} ({len(speed)} speeds)")
    table.add_column("parameter")
    for fit in fits:
        table.add_column(fit.method, justify="right")
    table.add_column("paper (Eq. 42)", justify="right")
    names = ("Fc+", "Fs+", "alpha+", "Vs+", "Fc-", "Fs-", "alpha-", "Vs-")
    for i, name in enumerate(names):
        table.add_row(name, *(f"{fit.model.as_list()[i]:.4g}" for fit in fits),
                      f"{PAPER_FRICTION.as_list()[i]:.4g}")
    table.add_row("J = 1/2 sum e^2", *(f"{fit.objective:.4g}" for fit in fits), "298.666")
    table.add_row("rms error", *(f"{fit.rms_error:.4g}" for fit in fits), "")
    table.add_row("run time (s)", *(f"{fit.seconds:.3f}" for fit in fits), "")
    console().print(table)
    return 0


def write_sample(path: Path, seed: int) -> int:
    from bench.systems.palexo.friction_fit import synthetic

    output_file(path, "--write-sample")
    speed, torque = synthetic(seed=seed)
    rows = "".join(f"{v:.1f},{t:.4f}\n" for v, t in zip(speed, torque, strict=True))
    path.write_text("# hil-bench identify-friction sample: Eq. 42 plus Gaussian noise "
                    "(sigma 2 torque units), not a measurement\nspeed_rpm,torque\n" + rows)
    print(f"wrote {len(speed)} speeds to {path}; fit them with: hil-bench identify-friction "
          f"{path}")
    return 0
