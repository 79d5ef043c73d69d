"""``hil-bench list``: the scenarios, one line each."""

from __future__ import annotations

import argparse
from typing import Any


def add_parser(commands: Any) -> None:
    parser = commands.add_parser("list", help="list the scenarios")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bench.scenarios.registry import SCENARIOS

    width = max(len(name) for name in SCENARIOS)
    for s in SCENARIOS.values():
        options = " ".join(f"[--{o.name} {'|'.join(str(c).removesuffix('.0') for c in o.choices)}]"
                           if o.choices else f"[--{o.name} N]" for o in s.options)
        print(f"{s.name:<{width}}  {s.summary}  {options}")
    return 0
