"""``hil-bench list``: the scenarios, one line each; the systems: the three built in, and the
TOML system files in the current directory and two levels below it that ``hil-bench up`` can
run (a file with ``[[line]]`` and ``[[board]]`` tables that does not load is named apart, with
its first mistake); and the bench's own DBC files, which every command takes by name alone."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

SEED_SYSTEMS = {  # run through their scenarios (hil-bench run palexo-..., knee-..., transp-...)
    "palexo": "the PALExo network: an F28335 master and 15 nodes on 2 lines at 1 Mbit/s, the "
              "plant and the host",
    "knee": "KNEE: an F28379D main controller and the EHA node on 1 line at 1 Mbit/s, the "
            "GUI's serial link",
    "transp": "TRANSP: six joint nodes on 1 line at 1 Mbit/s and a python-can host at 500 Hz",
}


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("list", help="list the scenarios, the systems and the DBCs")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bench.contract.dbc import shipped_names
    from bench.scenarios.registry import SCENARIOS

    width = max(len(name) for name in SCENARIOS)
    for s in SCENARIOS.values():
        options = " ".join(f"[--{flag(o)} {'|'.join(str(c).removesuffix('.0') for c in o.choices)}]"
                           if o.choices else f"[--{flag(o)} {metavar(o)}]" for o in s.options)
        print(f"{s.name:<{width}}  {s.summary}  {options}")
    print("\nsystems built in (hil-bench run SYSTEM-...):")
    for name, summary in SEED_SYSTEMS.items():
        print(f"  {name:<8}{summary}")
    runnable, broken = toml_systems(Path.cwd())
    if runnable:
        print("\nsystem files here (hil-bench up FILE):")
        for path, summary in runnable:
            print(f"  {path}  {summary}")
    if broken:
        print("\nsystem files here that hil-bench up refuses:")
        for path, summary in broken:
            print(f"  {path}  {summary}")
    print(f"\nthe bench's DBC files (by name alone): {', '.join(shipped_names())}")
    return 0


def toml_systems(root: Path) -> tuple[list[tuple[Path, str]], list[tuple[Path, str]]]:
    """The system files under ``root`` (two levels down) that load, and those that do not,
    each with what it is or its first mistake."""
    import tomllib

    from bench.errors import BenchError
    from bench.systems.toml_file import load_system

    runnable, broken = [], []
    for path in sorted({*root.glob("*.toml"), *root.glob("*/*.toml"), *root.glob("*/*/*.toml")}):
        try:
            data = tomllib.loads(path.read_text())
        except (tomllib.TOMLDecodeError, OSError, UnicodeDecodeError):
            continue
        if not (isinstance(data.get("line"), list) and isinstance(data.get("board"), list)):
            continue  # not a system file (pyproject.toml, a fault matrix, ...)
        where = path.relative_to(root)
        try:
            system = load_system(path)
        except BenchError as exc:
            broken.append((where, str(exc).removeprefix(f"{path}: ")))
            continue
        described = ", ".join(f"{x.name} {x.bitrate}" for x in system.lines)
        runnable.append((where, f"{system.name}: {len(system.boards)} board(s) on "
                                f"{described}"))
    return runnable, broken


def flag(option: Any) -> str:
    """The option as it is typed (``gui_log`` -> ``gui-log``)."""
    return str(option.name).replace("_", "-")


def metavar(option: Any) -> str:
    return {int: "N", float: "X"}.get(option.kind, "FILE" if option.kind is Path else "TEXT")
