"""Every PALExo number in one place: the paper's where it gives one, the bench's choice (said
so) where it does not. The plant uses the *true* values; the master firmware its *nominal*
ones, which differ as a real model differs from the hardware it describes.

Units: SI at the rod (m, m/s, N, kg) unless a name says otherwise. The paper's friction model
(Eq. 42) is in motor torque units against motor speed in r/min. None of the numbers that map it
to the rod is in the paper, and none is fitted to a result: a 400 W servo motor rated at
3000 r/min (the top of the paper's identification range), whose drive counts torque in 0.1 %
of rated torque (the servo drives' usual unit), on a 10 mm lead ball screw of 90 % efficiency.
That makes one torque unit 0.72 N at the rod.

The plant's cylinder is not the paper's: its true friction is Eq. 42 with every parameter
moved by up to +-10 % (a seeded draw, ``FRICTION_UNIT_SEED``), as one unit of a product
differs from the one its datasheet was measured on. The master never sees it: it compensates
with what the host identified through the emulated cylinder (``palexo-identify``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from firmware_emulators.stribeck import PAPER_FRICTION, Stribeck, perturbed

G = 9.81

# Electric cylinder (PALEXO Eq. 13; mass and damping as in the paper's simulation)
ROD_MASS = 1.5  # M, kg (effective, moving parts reflected to the rod)
ROD_DAMPING = 0.1  # B, N s/m
STROKE = (0.0, 0.20)  # m
LEAD_M = 0.010  # m per motor revolution (bench's choice)
SCREW_EFFICIENCY = 0.9  # ball screw (bench's choice)
MOTOR_RATED_TORQUE = 400.0 / (3000.0 * 2 * math.pi / 60)  # N m: 400 W at 3000 r/min
TORQUE_UNIT = MOTOR_RATED_TORQUE / 1000  # N m: 0.1 % of rated torque
NEWTON_PER_FRICTION_UNIT = 2 * math.pi * SCREW_EFFICIENCY * TORQUE_UNIT / LEAD_M  # 0.720 N
FORCE_PER_AMP = 20.0  # N at the rod per A of motor current (bench's choice)
CURRENT_LIMIT = 20.0  # A, the DBC's range
CURRENT_TIME_CONSTANT = 0.001  # s, the driver's current loop (first order)
FRICTION_UNIT_SEED = 2020  # which unit of the cylinder this is
FRICTION_SPREAD = 0.10  # +-10 % per parameter of Eq. 42
TRUE_FRICTION: Stribeck = perturbed(PAPER_FRICTION, FRICTION_SPREAD, FRICTION_UNIT_SEED)
# Along the stroke the screw's friction is not constant (the nut's preload and the rod's
# straightness change with position): +-5 % around Eq. 36, with a 40 mm period (bench's choice).
# Averages over a stroke (the identification's) see little of it; the rig's reversals see it.
# The factor on the true friction: 1 + FRICTION_RIPPLE sin(2 pi x / FRICTION_RIPPLE_PERIOD).
FRICTION_RIPPLE = 0.05
FRICTION_RIPPLE_PERIOD = 0.040  # m


# Series elastic module: three stiffness levels by compression (two soft springs, then the stiff
# one; PALEXO Fig. 6 gives the shape, not the numbers): physics.sem_force.
SEM_STAGES = ((0.005, 5_000.0), (0.010, 10_000.0), (float("inf"), 100_000.0))  # (up to m, N/m)
RHEOSTAT_RANGE = 0.030  # m of deflection either way over the 0..3 V of the 12-bit ADC

# Gas spring in parallel with the cylinder: a constant supporting force (bench's choice).
GAS_SPRING_FORCE = 120.0  # N
GAS_SPRING_SLOPE = 100.0  # N/m of extension (it is not perfectly constant)

# Sagittal leg geometry (bench's choice, for a wearer of the paper's 160-190 cm range)
THIGH, SHANK = 0.45, 0.45  # m
TOP_ANCHORS = ((0.05, 0.10), (-0.05, 0.10))  # front, rear chain on the back frame, from the hip
SHOE_ANCHORS = ((0.10, 0.0), (-0.04, 0.0))  # on the shoe, from the ankle
CHAIN_FIXED_LENGTH = 0.85  # m of chain that is not cylinder stroke (universal, SEM, spherical)

# Masses (PALEXO: exoskeleton 27.8 kg with battery; wearer 79 kg)
EXO_MASS = 27.8
EXO_UPPER_MASS = 18.0  # kg carried by the chains: back frame, battery, hip (bench's choice)
WEARER_MASS = 79.0


@dataclass(frozen=True)
class MasterNominal:
    """What the master firmware believes (Eq. 13's nominal values at the rod)."""

    rod_mass: float = 1.4
    rod_damping: float = 0.15
    gas_spring: float = 110.0
    upper_mass: float = 17.0


NOMINAL = MasterNominal()


def rpm(speed: float) -> float:
    """Rod speed (m/s) as motor speed (r/min)."""
    return speed / LEAD_M * 60.0
