"""Who is where on the PALExo network: the nodes, their lines, their node ids and the DBC of
each line, as the firmware and the scenarios both need it."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from bench.contract.dbc import load_dbc, shipped_dbc

LINES = {"L": "palexo.left", "R": "palexo.right"}
DBC_NAMES = {"palexo.left": "palexo_left.dbc", "palexo.right": "palexo_right.dbc"}
CYCLE_NS = 4_000_000


def require_dbc(line: str) -> Path:
    """The DBC file of ``line``, or one clear error if the install does not have it."""
    return shipped_dbc(DBC_NAMES[line])


@dataclass(frozen=True)
class NodeSpec:
    name: str
    firmware: str
    line: str
    node_id: int
    board: str = "f28335"

    @property
    def cyclic_message(self) -> str:
        """The message this node sends every cycle (its role's, by its firmware)."""
        return f"{CYCLIC_MESSAGE_OF_FIRMWARE[self.firmware]}_{self.name}"


CYCLIC_MESSAGE_OF_FIRMWARE = {"palexo-motor": "MotorStatus", "palexo-angle": "Angle",
                              "palexo-info": "Info"}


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
    return load_dbc(require_dbc(line))


def message(line: str, name: str) -> Any:
    return database(line).get_message_by_name(name)
