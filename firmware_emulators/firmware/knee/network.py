"""Who is where on the KNEE network, as the firmware and the scenarios both need it: one
1 Mbit/s CAN line, the main controller, the EHA node, the host; the GUI's serial link."""

from __future__ import annotations

from bench.contract.dbc import ShippedDbc

LINE = "knee"
GUI_LINK = "gui"
DBC_NAME = "knee_exo.dbc"
CYCLE_NS = 1_000_000  # the main controller's and the EHA's loop: 1 kHz (docs/knee.md)
MAIN, EHA, HOST = "Main", "Eha", "Host"
NODE_IDS = {MAIN: 1, EHA: 2}
SUPERVISION_CYCLES = 20  # 20 ms without a valid frame: the other node is lost


_DBC = ShippedDbc(DBC_NAME)
require_dbc, database, message = _DBC.path, _DBC.database, _DBC.message
