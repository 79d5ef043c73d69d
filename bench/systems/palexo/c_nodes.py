"""The PALExo nodes whose firmware is C (firmware_emulators/firmware/palexo/c/): the sources,
the line's DBC (its generated C packs the frames), and the defines that make one source a
given node — its generated names, its phase in the cycle — with the ISRs' declared costs.
The numbers come from firmware_emulators.firmware.palexo.nodes, which the timing checks read
too, so the firmware and its judge share them."""

from __future__ import annotations

from pathlib import Path

from cantools.database.can.c_source import camel_to_snake_case

from firmware_emulators.c_firmware import CFirmware, c_doubles, conversions_cycles
from firmware_emulators.firmware.palexo import nodes as timing
from firmware_emulators.firmware.palexo.network import NodeSpec, require_dbc
from firmware_emulators.plant.palexo import params

SOURCES = Path(timing.__file__).resolve().parent / "c"
COMMON = SOURCES.parents[1] / "c"  # node.c: what every C node of the bench's networks does
HEARTBEAT_ISR_CYCLES = 2_000
# the information board's timer ISR only starts its two conversions and ends as they do; the
# end of conversion's ISR has the rest of what one Python ISR took (nodes.INFO_ISR_CYCLES)
SAMPLE_WINDOW = 16  # SYSCLK cycles: a conversion takes 16 + 44 (400 ns at 150 MHz)
INFO_START_CYCLES = conversions_cycles(2, SAMPLE_WINDOW)


# firmware -> (its source, its defines, its ISRs' cycles)
C_NODES: dict[str, tuple[str, dict[str, int | str], dict[str, int]]] = {
    "palexo-motor": ("motor_driver.c", {"PHASE_US": timing.MOTOR_PHASE_NS // 1000},
                     {"controlISR": timing.MOTOR_ISR_CYCLES}),
    "palexo-angle": ("angle_sensor.c", {}, {"sampleISR": timing.SENSOR_ISR_CYCLES}),
    "palexo-info": ("info_board.c",
                    {"RHEOSTAT_RANGE": repr(params.RHEOSTAT_RANGE),
                     "SAMPLE_WINDOW": f"{SAMPLE_WINDOW}U",
                     "SEM_LIMITS": c_doubles(tuple(limit for limit, _ in params.SEM_STAGES)),
                     "SEM_STIFFNESS": c_doubles(tuple(k for _, k in params.SEM_STAGES))},
                    {"startISR": INFO_START_CYCLES,
                     "semISR": timing.INFO_ISR_CYCLES - INFO_START_CYCLES}),
}


def spi_wiring(spec: NodeSpec) -> dict[str, str]:
    """An angle sensor's encoder on SPI-A: its joint's angle (the plant's signal)."""
    return {"A": f"{spec.name}.angle0"} if spec.firmware == "palexo-angle" else {}


def adc_wiring(spec: NodeSpec) -> tuple[dict[str, str], float]:
    """An information board's rheostats on ADCIN0 and 1 (the front and rear SEM, the plant's
    signals in volts), and its ADC's noise (V rms)."""
    if spec.firmware != "palexo-info":
        return {}, 0.0
    return {"A0": f"{spec.name}.sem1", "A1": f"{spec.name}.sem2"}, timing.SEM_ADC_NOISE_V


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
        (SOURCES / source, COMMON / "node.c"), (SOURCES, COMMON),
        tuple(sorted({**names, **{k: str(v) for k, v in defines.items()}}.items())),
        tuple(sorted({**cycles, "heartbeatISR": HEARTBEAT_ISR_CYCLES}.items())), dbc=(dbc,))
