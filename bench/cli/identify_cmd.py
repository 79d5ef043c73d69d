"""``hil-bench identify-friction DATA.csv``: fit Eq. 36 to (speed r/min, mean torque) rows."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from bench.errors import ConfigError


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("identify-friction",
                                 help="fit the asymmetric Stribeck friction model to a CSV")
    parser.add_argument("data", type=Path, help="CSV rows: speed (r/min), mean torque")
    parser.add_argument("--method", choices=("lsq", "ga", "both"), default="lsq")
    parser.add_argument("--population", type=int, default=200)
    parser.add_argument("--generations", type=int, default=400)
    parser.add_argument("--seed", type=int, default=0)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from rich.table import Table

    from bench.console import console
    from bench.friction.identify import identify, read_csv
    from firmware_emulators.firmware.palexo.control import PAPER_FRICTION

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
