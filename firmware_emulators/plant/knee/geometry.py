"""KNEE Eq. 1, the knee angle <-> cylinder stroke conversion, shared by the plant (which moves
the knee by the rod) and the main controller (which turns the profile into a knee angle).

``x_r^2 = l1^2 + l4^2 - 2 l1 l4 cos(theta2 - alpha)`` gives the mount-to-mount length; with
``theta2 = 180 deg - knee`` (the interior angle; the knee angle is flexion, 0 extended) the
length shortens as the knee flexes. The stroke is that length less the retracted length, so
that the extended knee sits at ``STROKE_AT_EXTENSION_MM``.
"""

from __future__ import annotations

import math

from firmware_emulators.plant.knee import params as P

_L1, _L4 = P.L1_MM, P.L4_MM


def mount_length_mm(knee_deg: float) -> float:
    theta2 = math.radians(180.0 - knee_deg)
    return math.sqrt(_L1**2 + _L4**2 - 2 * _L1 * _L4 * math.cos(theta2 - math.radians(P.ALPHA_DEG)))


RETRACTED_MM = mount_length_mm(0.0) - P.STROKE_AT_EXTENSION_MM


def stroke_mm(knee_deg: float) -> float:
    """The rod's stroke at ``knee_deg`` of flexion (not clipped to the cylinder)."""
    return mount_length_mm(knee_deg) - RETRACTED_MM


def knee_deg(stroke: float) -> float:
    """The inverse of :func:`stroke_mm` (the stroke clipped to where the law has a solution)."""
    length = stroke + RETRACTED_MM
    low, high = abs(_L1 - _L4), _L1 + _L4
    length = min(high, max(low, length))
    cosine = (_L1**2 + _L4**2 - length**2) / (2 * _L1 * _L4)
    theta2 = math.acos(max(-1.0, min(1.0, cosine))) + math.radians(P.ALPHA_DEG)
    return 180.0 - math.degrees(theta2)


KNEE_AT_ZERO_STROKE_DEG = knee_deg(0.0)  # the flexion where the rod is fully retracted
