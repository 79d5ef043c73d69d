"""The PALExo nodes whose firmware is C (firmware_emulators/firmware/palexo/c/): the sources,
the line's DBC (its generated C packs the frames), and the defines that make one source a
given node — its generated names, its phase in the cycle — with the ISRs' declared costs.
The numbers come from firmware_emulators.firmware.palexo.nodes, which the timing checks read
too, so the firmware and its judge share them."""

from __future__ import annotations

from pathlib import Path

from cantools.database.can.c_source import camel_to_snake_case

from firmware_emulators.c_firmware import CFirmware
from firmware_emulators.firmware.palexo import nodes as timing
from firmware_emulators.firmware.palexo.network import NodeSpec, require_dbc

SOURCES = Path(timing.__file__).resolve().parent / "c"
HEARTBEAT_ISR_CYCLES = 2_000
# firmware -> (its source, its defines, its ISRs' cycles)
C_NODES = {
    "palexo-motor": ("motor_driver.c", {"PHASE_US": timing.MOTOR_PHASE_NS // 1000},
                     {"controlISR": timing.MOTOR_ISR_CYCLES}),
    "palexo-angle": ("angle_sensor.c", {}, {"sampleISR": timing.SENSOR_ISR_CYCLES}),
}


def spi_wiring(spec: NodeSpec) -> dict[str, str]:
    """An angle sensor's encoder on SPI-A: its joint's angle (the plant's signal)."""
    return {"A": f"{spec.name}.angle0"} if spec.firmware == "palexo-angle" else {}


def c_firmware(spec: NodeSpec) -> CFirmware | None:
    """The C firmware of ``spec``'s node (None: its firmware is Python)."""
    known = C_NODES.get(spec.firmware)
    if known is None:
        return None
    source, defines, cycles = known
    dbc = require_dbc(spec.line)
    line_name, node_name = camel_to_snake_case(dbc.stem), camel_to_snake_case(spec.name)
    names = {"DBC": line_name, "DBC_UC": line_name.upper(), "NODE": node_name,
             "NODE_UC": node_name.upper(), "DBC_HEADER": f'"{line_name}.h"'}
    return CFirmware(
        (SOURCES / source, SOURCES / "node.c"), (SOURCES,),
        tuple(sorted({**names, **{k: str(v) for k, v in defines.items()}}.items())),
        tuple(sorted({**cycles, "heartbeatISR": HEARTBEAT_ISR_CYCLES}.items())), dbc=(dbc,))
