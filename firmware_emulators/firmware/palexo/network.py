"""Who is where on the PALExo network: the nodes, their lines, their node ids and the DBC of
each line, as the firmware and the scenarios both need it."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import cantools

from bench.errors import ConfigError

DBC_DIR = Path(__file__).resolve().parents[3] / "dbc"
LINES = {"L": "palexo.left", "R": "palexo.right"}
DBC_FILES = {"palexo.left": DBC_DIR / "palexo_left.dbc",
             "palexo.right": DBC_DIR / "palexo_right.dbc"}
CYCLE_NS = 4_000_000


def require_dbc(line: str) -> Path:
    """The DBC file of ``line``, or one clear error if it is not where the bench looks."""
    path = DBC_FILES[line]
    if not path.is_file():
        raise ConfigError(
            f"the DBC file of {line} is missing: no {path}. The bench reads its DBC files "
            "from the checkout it was installed from; install it editable from a checkout "
            "(pip install -e .) and keep the checkout's dbc/ directory")
    return path


@dataclass(frozen=True)
class NodeSpec:
    name: str
    firmware: str
    line: str
    node_id: int
    board: str = "f28335"


def nodes() -> list[NodeSpec]:
    """The 15 nodes besides the master, with the ids their heartbeats use (0x700 + id)."""
    out = []
    for side, base in (("L", 0), ("R", 16)):
        line = LINES[side]
        out += [NodeSpec(f"Motor{side}{k}", "palexo-motor", line, base + 1 + k, "f28379d")
                for k in (1, 2)]
        out += [NodeSpec(f"Angle{side}{k}", "palexo-angle", line, base + 3 + k)
                for k in range(1, 5)]
        out.append(NodeSpec(f"Info{side}", "palexo-info", line, base + 8))
    out.append(NodeSpec("AngleBack", "palexo-angle", LINES["L"], 9))
    return out


@cache
def database(line: str) -> Any:
    return cantools.database.load_file(str(require_dbc(line)))


def message(line: str, name: str) -> Any:
    return database(line).get_message_by_name(name)
