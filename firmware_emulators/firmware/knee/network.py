"""Who is where on the KNEE network, as the firmware and the scenarios both need it: one
1 Mbit/s CAN line, the main controller, the EHA node, the host; the GUI's serial link."""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import Any

from bench.contract.dbc import load_dbc, shipped_dbc

LINE = "knee"
GUI_LINK = "gui"
DBC_NAME = "knee_exo.dbc"
CYCLE_NS = 1_000_000  # the main controller's and the EHA's loop: 1 kHz (docs/knee.md)
MAIN, EHA, HOST = "Main", "Eha", "Host"
NODE_IDS = {MAIN: 1, EHA: 2}
SUPERVISION_CYCLES = 20  # 20 ms without a valid frame: the other node is lost


def require_dbc() -> Path:
    return shipped_dbc(DBC_NAME)


@cache
def database() -> Any:
    return load_dbc(require_dbc())


def message(name: str) -> Any:
    return database().get_message_by_name(name)
