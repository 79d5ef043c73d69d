"""Every KNEE number in one place: the paper's where it gives one (KNEE §2-3), the bench's
choice where it does not, said so next to it. The plant uses these as the truth; the firmware
reads the sensor scalings and limits from here too (a firmware is written against its
hardware's data sheet).
"""

from __future__ import annotations

import math

G = 9.81

# Knee cylinder geometry (Eq. 1): the cosine law between the cylinder's two mounts.
L1_MM = 308.0  # paper
L4_MM = 102.0  # paper
# alpha is not in the paper. The cosine law's angle is theta2 - alpha with theta2 the knee's
# interior angle (180 deg extended); alpha = 23 deg puts the 0..55 deg walking knee over 60 mm
# of stroke, as the paper's Fig. 3 reads (a geometry choice: docs/knee.md).
ALPHA_DEG = 23.0
STROKE_MM = 120.0  # paper: a 120 mm cylinder
STROKE_AT_EXTENSION_MM = 118.0  # bench: full extension leaves 2 mm to the end stop

# EHA: bidirectional piston pump on a motor, one cylinder (bench's choices, a small EHA)
PISTON_AREA_M2 = math.pi * 0.010**2  # 20 mm bore
# Per revolution: the pump the paper's figures imply. "When the knee length was estimated well,
# the speed was maintained between 1000 and -1000 rpm" (KNEE §3): the wearer's own stroke speed
# at 90 steps/min has its p95 at 286 mm/s (normative gait and Eq. 1), which 1000 rpm moves with
# 5.4 cm^3/rev. A calibration to the paper's figure (docs/knee.md); the bench first had 3.2.
PUMP_DISPLACEMENT_M3 = 5.4e-6
MOTOR_SPEED_LIMIT_RPM = 3500.0  # paper: peaks up to 3500 rpm
MOTOR_TIME_CONSTANT_S = 0.012  # motor and pump speed, first order
HYDRAULIC_TIME_CONSTANT_S = 0.004  # the oil's compliance: rod speed lags the pump's flow
LEAKAGE_M3_PER_S_PA = 2.0e-13  # internal leakage across the pump and piston
ROD_COULOMB_N = 40.0  # seal friction
ROD_VISCOUS_N_S_PER_M = 300.0
PRESSURE_FULL_SCALE_BAR = 400.0  # the transducer (DBC range)

# The wearer (bench's choices)
WEARER_MASS_KG = 70.0
STRAP_STIFFNESS_N_PER_M = 20_000.0  # thigh and shank cuffs, reflected to the rod
STRAP_DAMPING_N_S_PER_M = 400.0

# Sensors
ADC_FULL_SCALE_V = 3.0  # the F28x 12-bit ADC reference
LOAD_CELL_FULL_SCALE_KGF = 100.0  # paper: up to 100 kgf, over the ADC's 0..3 V
LOAD_CELL_PRELOAD_KGF = 0.4  # the insole's straps press each cell a little in swing
LOAD_CELL_NOISE_V = 0.003  # amplifier noise (the board's ADC noise)
LVDT_V_PER_MM = ADC_FULL_SCALE_V / STROKE_MM  # 0..3 V over the stroke


def kgf_to_volts(kgf: float) -> float:
    return max(0.0, min(ADC_FULL_SCALE_V, kgf / LOAD_CELL_FULL_SCALE_KGF * ADC_FULL_SCALE_V))


def pressure_volts(bar: float) -> float:
    return max(0.0, min(ADC_FULL_SCALE_V, abs(bar) / PRESSURE_FULL_SCALE_BAR * ADC_FULL_SCALE_V))
