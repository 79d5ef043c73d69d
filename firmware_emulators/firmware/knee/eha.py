"""The KNEE EHA low-level node's numbers (a TMS320F28335): the knee cylinder's position loop
at 1 kHz. Its firmware is C (``knee/c/eha.c``; bench/systems/knee/c_nodes.py builds it with
these numbers, and the fault reactions read its fault codes).

Each cycle it reads the stroke reference from ``EhaCommand``, the LVDT (ADC channel 0, 0..3 V
over the 120 mm stroke) and the pressure transducer (channel 1), runs a sliding-mode position
loop and writes the pump motor's speed command, limited to +-3500 rpm; it reports position,
speed, pressure and faults in ``EhaStatus``.

The law: KNEE Eq. 9 is garbled in the text (an adaptive, model-based law with a ``k sat(s /
phi)`` term); this is the faithful stand-in the issue names. With ``e = r - x``, ``s = de/dt +
lambda e``, the speed command is the reference's own speed as feed-forward plus ``k sat(s /
phi)``; ``k``, ``lambda`` and ``phi`` are board parameters (the paper raised k and lowered
lambda for a quick swing, at the price of larger transient errors at motor reversal).

Supervision: no valid command for 20 ms and the node holds the rod where it is (reference =
the position then) and reports ``reference_lost`` until commands come back.
"""

from __future__ import annotations

from bench.errors import ConfigError
from firmware_emulators.plant.knee import params as P

ISR_CYCLES = 18_000  # 120 us at 150 MHz: two conversions, the law, one frame
FAULT = {"none": 0, "stroke_limit": 4, "reference_lost": 5}
# rpm for 1 mm/s of rod speed: the pump's displacement over the piston's area
RPM_PER_MM_S = 60 * P.PISTON_AREA_M2 / (P.PUMP_DISPLACEMENT_M3 * 1000)
# The law's switching gain as rod speed (the 1200 rpm it had on a 3.2 cm^3 pump), so that the
# pump's size does not change the loop
SWITCHING_MM_S = 204.0


def law_gains(params: dict[str, str]) -> tuple[float, float, float]:
    """The law's k (rpm), lambda (1/s) and phi from a board's params (``k_rpm``, ``lambda``,
    ``phi``), each defaulting to the bench's value."""
    defaults = {"k_rpm": SWITCHING_MM_S * RPM_PER_MM_S, "lambda": 25.0, "phi": 100.0}
    gains = []
    for key, default in defaults.items():
        try:
            gains.append(float(params.get(key, default)))
        except ValueError:
            raise ConfigError(f"board Eha: param {key} = {params[key]!r}: give a number"
                              ) from None
    return gains[0], gains[1], gains[2]
