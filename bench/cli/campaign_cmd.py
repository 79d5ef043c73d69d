"""``hil-bench campaign SYSTEM``: every fault kind against the system's scenario (or the
cells of ``--faults FILE``), a table of fault x scenario with detected / latency / reaction /
verdict, exit 1 if any cell fails, and ``--junitxml`` with one test case per cell."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from bench.errors import ConfigError
from bench.user_files import output_file

CELL_FAILED = 1


def add_parser(commands: Any) -> None:
    from bench.systems.seeds import SYSTEMS

    parser = commands.add_parser(
        "campaign", help="inject every fault kind into a system and tabulate its reactions",
        description="Run each cell (a scenario with its faults) and judge it by the system's "
                    "reactions (docs/faults.md).")
    parser.add_argument("system", choices=SYSTEMS, help="whose reactions judge the runs")
    parser.add_argument("--faults", type=Path, metavar="FILE.toml",
                        help="the cells to run ([[cell]] scenario, faults, duration); default: "
                             "the system's own matrix")
    parser.add_argument("--junitxml", type=Path, metavar="FILE.xml",
                        help="write one JUnit test case per cell here")
    parser.add_argument("--jobs", type=int, default=1, metavar="N",
                        help="cells run at once, each a whole network (default 1)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bench.faults.campaign import run_campaign
    from bench.faults.matrix import default_matrix, load_matrix

    if not 1 <= args.jobs <= 64:
        raise ConfigError(f"--jobs {args.jobs}: give 1..64")
    if args.junitxml is not None:
        output_file(args.junitxml, "--junitxml")
    cells = load_matrix(args.faults) if args.faults is not None else default_matrix(args.system)
    from bench.console import console

    out = console()
    out.print(f"campaign {args.system}: {len(cells)} cells, {args.jobs} at a time")
    results = run_campaign(cells, args.jobs, lambda r: out.print(
        f"  {r.cell.id}: {r.summary()['verdict']} ({r.wall_s:.1f} s)"))
    print_table(args.system, results, out)
    if args.junitxml is not None:
        from bench.faults.junit import write_junit

        write_junit(args.junitxml, args.system, results)
    failed = [r for r in results if not r.passed]
    out.print(f"campaign {args.system}: {len(results) - len(failed)} of {len(results)} cells "
              "passed")
    return CELL_FAILED if failed else 0


def print_table(system: str, results: list[Any], out: Any) -> None:
    from rich.table import Table

    table = Table(title=f"fault campaign: {system}")
    for column in ("fault", "scenario", "detected", "latency", "reaction", "verdict"):
        table.add_column(column)
    for result in results:
        s = result.summary()
        verdict = {"pass": "[green]pass[/]", "FAIL": "[red bold]FAIL[/]"}.get(
            s["verdict"], f"[red bold]{s['verdict']}[/]")
        table.add_row(" ".join(f.text for f in result.cell.faults), result.cell.scenario,
                      s["detected"], s["latency"], s["reaction"], verdict)
    out.print(table)
    for result in results:
        if result.error is not None:
            out.print(f"[red]{result.cell.id}: the run failed: {result.error}[/]")
