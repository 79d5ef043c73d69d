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

The numbers are here; the motions themselves are computed with the rest of the plant's physics
(:mod:`firmware_emulators.plant.palexo.physics`: ``pose_at(motion, t)``):

- ``swing``: hip ``SWING_HIP sin(wt)``, knee ``SWING_HIP / 2 (1 - cos wt)``, shoe flat.
- ``friction``: the hand at ``FRICTION_AMPLITUDE sin(wt)``, ``w = peak speed / amplitude``.
- ``squat``: lean ``SQUAT_LEAN (1 - cos wt) / 2`` at hip and ankle, twice that at the knee;
  the upper body's vertical acceleration is the second derivative of the hip's height
  ``(THIGH + SHANK) cos(lean)``.
- ``walk``: per leg, stance (hip +15 -> -15 deg, knee 5 + 10 sin, on the ground), then swing
  (hip back to +15 on a half cosine, knee 5 + 50 sin, the toe lifted 10 deg); the trunk leans
  5 deg and bobs +-1.5 cm twice per gait cycle.
"""

from __future__ import annotations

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


SWING_HZ = 0.35
SWING_HIP = 8.4  # deg: 0.30 m/s peak at the ankle at SWING_HZ
SQUAT_HZ = 0.5
SQUAT_LEAN = 25.0
GAIT_S = 1.8
STANCE_FRACTION = 0.6
FRICTION_AMPLITUDE = 0.08
FRICTION_PEAK_SPEED = 0.2
