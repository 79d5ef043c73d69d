"""Every PALExo number in one place: the paper's where it gives one, the bench's choice (said
so) where it does not. The plant uses the *true* values; the master firmware its *nominal*
ones, which differ as a real model differs from the hardware it describes.

Units: SI at the rod (m, m/s, N, kg) unless a name says otherwise. The paper's friction model
(Eq. 42) is in motor torque units against motor speed in r/min; ``LEAD_M`` and
``NEWTON_PER_FRICTION_UNIT`` map it to the rod (neither is in the paper: the lead is a common
electric-cylinder ball screw, and the torque unit is chosen so that the uncompensated friction at
0.2 m/s, 177 units, is about the 124 N the paper reads at the SEM).
"""

from __future__ import annotations

from dataclasses import dataclass

from firmware_emulators.stribeck import PAPER_FRICTION, Stribeck

G = 9.81

# Electric cylinder (PALEXO Eq. 13; mass and damping as in the paper's simulation)
ROD_MASS = 1.5  # M, kg (effective, moving parts reflected to the rod)
ROD_DAMPING = 0.1  # B, N s/m
STROKE = (0.0, 0.20)  # m
LEAD_M = 0.010  # m per motor revolution (bench's choice)
NEWTON_PER_FRICTION_UNIT = 0.70  # bench's choice, see above
FORCE_PER_AMP = 20.0  # N at the rod per A of motor current (bench's choice)
CURRENT_LIMIT = 20.0  # A, the DBC's range
CURRENT_TIME_CONSTANT = 0.001  # s, the driver's current loop (first order)
TRUE_FRICTION: Stribeck = PAPER_FRICTION  # the plant's friction is the paper's identified one

# Series elastic module: three stiffness levels by compression (two soft springs, then the stiff
# one; PALEXO Fig. 6 gives the shape, not the numbers).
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


def sem_force(compression: float) -> float:
    """The SEM's force (N, positive when compressed) at ``compression`` (m)."""
    sign = 1.0 if compression >= 0 else -1.0
    left, force, start = abs(compression), 0.0, 0.0
    for limit, stiffness in SEM_STAGES:
        span = min(left, limit - start)
        force += span * stiffness
        left -= span
        start = limit
        if left <= 0:
            break
    return sign * force


def sem_compression(force: float) -> float:
    """The inverse of :func:`sem_force`."""
    sign = 1.0 if force >= 0 else -1.0
    left, compression, start = abs(force), 0.0, 0.0
    for limit, stiffness in SEM_STAGES:
        stage_force = (limit - start) * stiffness
        if left <= stage_force:
            return sign * (compression + left / stiffness)
        compression += limit - start
        left -= stage_force
        start = limit
    return sign * compression


def rpm(speed: float) -> float:
    """Rod speed (m/s) as motor speed (r/min)."""
    return speed / LEAD_M * 60.0
