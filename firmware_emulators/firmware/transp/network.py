"""Who is where on the TRANSP network, as the firmware, the plant and the scenarios need it:
one 1 Mbit/s CAN line, six joint nodes (hip, knee, ankle per leg) and the host, whose PC closes
the loop; every frame is in ``dbc/transparent_exo.dbc``."""

from __future__ import annotations

from bench.contract.dbc import ShippedDbc

LINE = "transp"
DBC_NAME = "transparent_exo.dbc"
HOST = "Host"
LEGS = ("Left", "Right")
JOINTS = ("Hip", "Knee", "Ankle")
NODES = tuple(f"{joint}{leg}" for leg in LEGS for joint in JOINTS)
NODE_IDS = {name: k + 1 for k, name in enumerate(NODES)}
DEFAULT_PERIOD_NS = 2_000_000  # 500 Hz: the paper's recording rate (its control rate is not given)
DRIVE_PERIOD_NS = 10_000_000
SUPERVISION_NS = 20_000_000  # no valid command for 20 ms: the node unpowers its motor


def leg_and_joint(node: str) -> tuple[str, str]:
    """``"KneeLeft"`` -> ``("Left", "Knee")``."""
    for leg in LEGS:
        if node.endswith(leg) and node[: -len(leg)] in JOINTS:
            return leg, node[: -len(leg)]
    raise KeyError(node)


_DBC = ShippedDbc(DBC_NAME)
require_dbc, database, message = _DBC.path, _DBC.database, _DBC.message
