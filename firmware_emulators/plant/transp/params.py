"""Every TRANSP number in one place: the paper's where it gives one (TRANSP §II), the bench's
choice where it does not, said so next to it. The plant uses these as the truth; the joint
nodes' firmware reads the sensor scalings from here (its hardware's data sheet) and the host's
controller reads only the paper's parameters (Tables 1 and 2, J_e, N) and its own estimates.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from firmware_emulators.plant.transp.exo_model import TABLE1

G = 9.81
JOINTS = ("hip", "knee", "ankle")
LEGS = ("left", "right")

# Actuators (paper): EC 45 flat 70 W through a CSD-20 harmonic drive, N = 160; Eq. 6.
N = 160
J_MOTOR, J_GEAR, J_ADAPTER = 1.81e-5, 9.0e-6, 2.0e-6  # kg m^2 (paper)
J_E = (J_MOTOR + J_GEAR + J_ADAPTER) * N**2  # 0.7475 kg m^2; the paper rounds to 0.745
# EC 45 flat 70 W, 24 V winding: torque constant 36.9 mN m/A (data sheet, bench's choice of
# winding). The harmonic drive's losses are in Table 1's friction, so no efficiency here.
TORQUE_CONSTANT_NM_PER_A = 0.0369
CURRENT_LIMIT_A = 8.0  # the driver's peak current (bench's choice; 47 N m at the joint)
CURRENT_TIME_CONSTANT_S = 0.0005  # the driver's current loop, first order (bench's choice)

# Friction, Eq. 7: the plant's truth is Table 1 (paper) per joint (tau_C, tau_S, theta'_S,
# sigma), from the device's model (exo_model.py), which the host's controller uses too.
FRICTION = dict(TABLE1)
# Eq. 7 as printed is not odd in speed; the plant multiplies its Coulomb and Stribeck terms by
# sign(theta'), smoothed over this speed so the integration stays well posed (bench's choice).
FRICTION_SMOOTHING_RAD_S = 0.002

# The exoskeleton's masses (not in the paper): each actuator (motor, harmonic drive, housing,
# potentiometer, strain gauges) 1.2 kg, point masses at the link ends as in Eqs. 1-4; the
# lateral bars weightless (the paper's assumption).
ACTUATOR_MASS_KG = 1.2

# Subjects (paper): 72.2 +- 12.1 kg, 1.76 +- 0.04 m; subject 0 is the mean one, subjects 1..5
# are drawn from those (normal, seeded). Segment lengths from Winter's anthropometric table:
# thigh 0.245 H, shank 0.246 H; segment masses 0.100 M (thigh), 0.0465 M (shank), 0.0145 M
# (foot), radii of gyration about the joint 0.540 L (thigh), 0.528 L (shank), 0.690 x foot
# length (0.152 H) for the foot.
MASS_KG, MASS_SD_KG = 72.2, 12.1
HEIGHT_M, HEIGHT_SD_M = 1.76, 0.04


@dataclass(frozen=True)
class Subject:
    mass_kg: float
    height_m: float

    @property
    def thigh_m(self) -> float:
        return 0.245 * self.height_m

    @property
    def shank_m(self) -> float:
        return 0.246 * self.height_m

    def limb_inertia(self, joint: str) -> float:
        """The wearer's segment distal to ``joint`` about it, kg m^2 (what the wearer's own
        tracking moves; the rest of the leg is the wearer's business)."""
        m, h = self.mass_kg, self.height_m
        if joint == "hip":
            return 0.100 * m * (0.540 * 0.245 * h) ** 2
        if joint == "knee":
            return 0.0465 * m * (0.528 * 0.246 * h) ** 2
        return 0.0145 * m * (0.690 * 0.152 * h) ** 2


def subject(number: int, seed: int = 1) -> Subject:
    if number == 0:
        return Subject(MASS_KG, HEIGHT_M)
    rng = random.Random(f"transp-subject:{seed}:{number}")
    return Subject(max(45.0, rng.gauss(MASS_KG, MASS_SD_KG)),
                   max(1.6, rng.gauss(HEIGHT_M, HEIGHT_SD_M)))


# The wearer (bench's choices, from ranges in the gait literature, not tuned to the paper's
# results): joint-space tracking of the normative gait with a quasi-stiffness of 3 N m/rad per
# kg of body mass and 5 % of it as damping (s), feed-forward of the reference's acceleration
# through the limb's own inertia; coupled to the exoskeleton by the cuffs.
WEARER_STIFFNESS_NM_PER_RAD_KG = 3.0
WEARER_DAMPING_S = 0.05
CUFF_STIFFNESS_NM_PER_RAD = 400.0  # straps: ~10 kN/m at a 0.2 m lever
CUFF_DAMPING_NM_S_PER_RAD = 2.0
# Cadence is the wearer's input per condition, from the paper (TRANSP §III, Fig. 8c): its
# explanation is behavioural (attention and balance), not mechanical, so the bench takes it as
# given, a calibration. NoExo 93.7 +- 8.7 and ExoTransp 50.9 +- 1.1 steps/min are in the text;
# ExoOff's mean is only in the figure, and the text finds it no different from ExoTransp's
# (p = 0.644): the bench gives ExoOff ExoTransp's. Subject 0 walks at the mean; subjects 1..5
# at a seeded draw from the mean and sd, a fresh one per condition (each trial its own).
CADENCE_STEPS_MIN = {"no-exo": (93.7, 8.7), "transparent": (50.9, 1.1), "exo-off": (50.9, 1.1)}
# Stance lasts longer when walking slower: stance % = 64.2 - 3.5 x speed (m/s) (Kirtley,
# Whittle and Jefferson 1985, "Influence of walking speed on gait parameters", J. Biomed.
# Eng. 7: 282-288), with the speed the wearer intends: its cadence over its free stride.
STANCE_PCT_AT_REST, STANCE_PCT_PER_M_S = 64.2, 3.5
CADENCE_RANGE = (30.0, 130.0)  # steps/min the normative curves are stretched over


def cadence(mode: str, number: int, seed: int = 1) -> float:
    """The steps per minute subject ``number`` walks at in condition ``mode``."""
    mean, sd = CADENCE_STEPS_MIN[mode]
    if number == 0:
        return mean
    return random.Random(f"transp-cadence:{seed}:{number}:{mode}").gauss(mean, sd)

# Sensors, conditioned to the joint node's 12-bit ADC (0..3 V)
ADC_FULL_SCALE_V = 3.0
POT_RANGE_DEG = 340.0  # potentiometer's electrical travel, centred on 0 deg standing
# the strain-gauge bridge amplifier: +-80 N m over 0..3 V (the actuators' peak with margin: the
# 8 A limit is 47 N m at the joint, and the sensor also sees the link's inertia and friction)
TORQUE_RANGE_NM = 80.0
CURRENT_MONITOR_A = 8.0  # the driver's analog monitors: +-8 A, +-8000 rpm over 0..3 V
SPEED_MONITOR_RPM = 8000.0
FSR_FULL_SCALE_KGF = 100.0


def bipolar_volts(value: float, full_scale: float) -> float:
    """``value`` in +-``full_scale`` as 0..3 V, centred at 1.5 V, clipped to the rails."""
    return max(0.0, min(ADC_FULL_SCALE_V, ADC_FULL_SCALE_V / 2 * (1 + value / full_scale)))


def from_bipolar(volts: float, full_scale: float) -> float:
    return (2 * volts / ADC_FULL_SCALE_V - 1) * full_scale


def deg(rad: float) -> float:
    return rad * 180.0 / math.pi
