"""``hil-bench list``: the scenarios, one line each; then the systems: the built-in PALExo
network, and every TOML system file in the current directory and two levels below it (a file
with ``[[line]]`` and ``[[board]]`` tables; it is read, not checked: ``hil-bench up`` checks)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("list", help="list the scenarios and the systems")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bench.scenarios.registry import SCENARIOS

    width = max(len(name) for name in SCENARIOS)
    for s in SCENARIOS.values():
        options = " ".join(f"[--{flag(o)} {'|'.join(str(c).removesuffix('.0') for c in o.choices)}]"
                           if o.choices else f"[--{flag(o)} {metavar(o)}]" for o in s.options)
        print(f"{s.name:<{width}}  {s.summary}  {options}")
    print("\nsystems (hil-bench up FILE):")
    print("  palexo (built in)  the PALExo network: 16 boards on 2 lines at 1 Mbit/s, the plant "
          "and the host; run it through the palexo-* scenarios")
    for path, summary in toml_systems(Path.cwd()):
        print(f"  {path}  {summary}")
    return 0


def toml_systems(root: Path) -> list[tuple[Path, str]]:
    import tomllib

    found = []
    for path in sorted({*root.glob("*.toml"), *root.glob("*/*.toml"), *root.glob("*/*/*.toml")}):
        try:
            data = tomllib.loads(path.read_text())
        except (tomllib.TOMLDecodeError, OSError, UnicodeDecodeError):
            continue
        lines, boards = data.get("line"), data.get("board")
        if not (isinstance(lines, list) and isinstance(boards, list)):
            continue
        described = ", ".join(f"{x.get('name')} {x.get('bitrate')}" for x in lines
                              if isinstance(x, dict))
        found.append((path.relative_to(root), f"{data.get('name', path.stem)}: {len(boards)} "
                                              f"board(s) on {described}"))
    return found


def flag(option: Any) -> str:
    """The option as it is typed (``gui_log`` -> ``gui-log``)."""
    return str(option.name).replace("_", "-")


def metavar(option: Any) -> str:
    return {int: "N", float: "X"}.get(option.kind, "FILE" if option.kind is Path else "TEXT")
