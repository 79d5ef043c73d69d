"""What the wearer (or the experimenter's hand) does in each PALExo experiment, as functions of
time: joint angles per leg, which foot is on the ground, the upper body's vertical acceleration,
and for the friction rig the hand's position along the chain.

- ``swing``: the left foot strapped to the shoe, the leg swung back and forth (hip +-8.4 deg
  with half as much knee flexion, 0.35 Hz) at 0.3 m/s peak foot speed (the paper's "about
  0.3 m/s", read as the friction rig's 0.2 m/s is: the peak of the reciprocation); the right leg
  stands still.
- ``friction``: the left front chain alone on the rig, the SEM's end moved by hand
  sinusoidally at 0.2 m/s peak over +-80 mm; the other chains idle.
- ``squat``: both feet on the ground, squats at 0.5 Hz down to 25 deg of shank lean.
- ``identify``: the friction rig with the SEM's end free (no hand): the master drives the left
  front cylinder at constant speeds (``firmware/palexo/identify.py``); nothing moves the end.
- ``walk``: 2 km/h, 1.0 m stride (1.8 s gait cycle), 60 % stance per leg, legs half a cycle apart.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

MOTIONS = ("swing", "friction", "identify", "squat", "walk")


@dataclass(frozen=True)
class LegPose:
    hip: float  # deg, flexion forward positive
    knee: float  # deg, flexion positive
    ankle: float  # deg
    abduction: float  # deg
    on_ground: bool


@dataclass(frozen=True)
class Pose:
    left: LegPose
    right: LegPose
    back: float  # deg, trunk lean
    upper_accel: float  # m/s^2, vertical acceleration of the upper body
    hand: float = 0.0  # m, friction rig: the SEM end's position along the chain


STAND = LegPose(0.0, 0.0, 0.0, 0.0, True)
SWING_HZ = 0.35
SWING_HIP = 8.4  # deg: 0.30 m/s peak at the ankle at SWING_HZ
SQUAT_HZ = 0.5
SQUAT_LEAN = 25.0
GAIT_S = 1.8
STANCE_FRACTION = 0.6
FRICTION_AMPLITUDE = 0.08
FRICTION_PEAK_SPEED = 0.2


def swing(t: float) -> Pose:
    w = 2 * math.pi * SWING_HZ
    hip = SWING_HIP * math.sin(w * t)
    knee = SWING_HIP / 2 * (1 - math.cos(w * t))
    left = LegPose(hip, knee, knee - hip, 0.0, False)
    return Pose(left, STAND, 0.0, 0.0)


def friction(t: float) -> Pose:
    w = FRICTION_PEAK_SPEED / FRICTION_AMPLITUDE
    return Pose(STAND, STAND, 0.0, 0.0, hand=FRICTION_AMPLITUDE * math.sin(w * t))


def squat(t: float) -> Pose:
    w = 2 * math.pi * SQUAT_HZ
    lean = SQUAT_LEAN * (1 - math.cos(w * t)) / 2
    beta = math.radians(lean)
    leg = LegPose(lean, 2 * lean, lean, 0.0, True)
    # hip height (THIGH + SHANK) cos(beta): its second derivative
    dbeta = math.radians(SQUAT_LEAN) / 2 * w * math.sin(w * t)
    ddbeta = math.radians(SQUAT_LEAN) / 2 * w * w * math.cos(w * t)
    accel = -0.9 * (math.cos(beta) * dbeta ** 2 + math.sin(beta) * ddbeta)
    return Pose(leg, leg, 0.0, accel)


def _gait_leg(phase: float) -> LegPose:
    """One leg at gait ``phase`` in [0, 1): stance first (hip +15 -> -15 deg), then swing."""
    if phase < STANCE_FRACTION:
        u = phase / STANCE_FRACTION
        hip = 15.0 - 30.0 * u
        knee = 5.0 + 10.0 * math.sin(math.pi * u)
        return LegPose(hip, knee, knee - hip, 2.0, True)
    u = (phase - STANCE_FRACTION) / (1 - STANCE_FRACTION)
    hip = -15.0 + 30.0 * (1 - math.cos(math.pi * u)) / 2
    knee = 5.0 + 50.0 * math.sin(math.pi * u)
    return LegPose(hip, knee, knee - hip - 10.0 * math.sin(math.pi * u), -2.0, False)


def walk(t: float) -> Pose:
    phase = (t / GAIT_S) % 1.0
    w = 4 * math.pi / GAIT_S  # the upper body bobs twice per gait cycle, +-1.5 cm
    return Pose(_gait_leg(phase), _gait_leg((phase + 0.5) % 1.0), 5.0,
                -0.015 * w * w * math.cos(w * t))


def identify(t: float) -> Pose:
    del t
    return Pose(STAND, STAND, 0.0, 0.0)


BY_NAME = {"swing": swing, "friction": friction, "identify": identify, "squat": squat,
           "walk": walk}
