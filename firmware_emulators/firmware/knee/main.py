"""The KNEE main controller's numbers: a TI F28379D running the fuzzy knee profile at 1 kHz.

Its firmware is C (``knee/c/main.c``, with ``fuzzy.c`` and ``telemetry.c``): each 1 ms cycle
(CPU timer 1's ISR) it reads the left and right hip and the knee from three 12-bit absolute
encoders (SPI-A, -B, -C, each calibrated to 0 deg standing, CCW positive, by its zero count) and
the six plantar load cells (left heel, metatarsal, toe, then right) on ADCIN0..5; the left shoe's
summed cell voltage against the threshold gives the gait phase; the fuzzy profile
(:mod:`~firmware_emulators.firmware.knee.fuzzy`, the design's model of it) filtered by Eq. 7's
moving average over ``k`` samples is the stroke reference sent to the EHA in ``EhaCommand``.
Every 10th cycle it sends ``KneeStatus`` and one telemetry frame
(:mod:`firmware_emulators.firmware.knee.telemetry`) into its software transmit buffer, which each
cycle tops up SCI-A's 16-byte FIFO. Supervision: no valid ``EhaStatus`` for 20 ms and
``KneeStatus`` and the telemetry flag the EHA as lost.

Why 1 kHz: the EHA's position loop runs at 1 kHz and needs a fresh reference every cycle; the
profile's own dynamics (a gait cycle of about 1.3 s) would allow 100 Hz, but a 10 ms step in
the reference would be a 10 ms staircase the EHA chases (docs/knee.md). The build of its C
(bench/systems/knee/c_nodes.py) takes these numbers, and the timing checks read them too.
"""

from __future__ import annotations

from firmware_emulators.firmware.knee import telemetry as T
from firmware_emulators.firmware.knee.network import CYCLE_NS

ENCODERS = ("hip_left", "hip_right", "knee")  # on SPI-A, -B, -C
CELLS = tuple(f"{side}_{cell}" for side in ("left", "right") for cell in ("heel", "meta", "toe"))
TELEMETRY_EVERY = T.PERIOD_NS // CYCLE_NS
ZERO_COUNTS = {"hip_left": 1130, "hip_right": 2987, "knee": 405}  # where each was calibrated
# Declared cycle costs (C28x cycles at 200 MHz)
COST_BASE = 6_000  # entry, mailboxes, host command, supervision
COST_FUZZY = 24_000  # memberships, four rules, Eq. 6 on the grid, Eq. 7
COST_TELEMETRY = 3_000  # packing, CRC, COBS, once every 10 cycles
COST_SCI_BYTE = 40  # each byte still waiting for the FIFO, every cycle
