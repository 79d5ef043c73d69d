"""The wearer's leg as a planar chain from the hip joint, the pelvis level: a segment at angle
``theta`` forward of the vertical points along ``(sin theta, -cos theta)``; the thigh at the
hip's flexion, the shank at hip - knee flexion, the foot at hip - knee + ankle dorsiflexion
(dorsiflexion turns the toes up, as the recording's legs have it), the heel 0.039 H below the
ankle along the foot (Winter's anthropometric ankle height). The plant uses it for the
wearer's free stride (its stance time depends on its speed); the scenarios' gait parameters,
for every stride (:mod:`bench.systems.transp.gait_params`)."""

from __future__ import annotations

import functools
from typing import TypeVar

import numpy as np

from firmware_emulators.plant import gait
from firmware_emulators.plant.transp import params as P

ANKLE_HEIGHT_PER_H = 0.039
Angle = TypeVar("Angle", float, np.ndarray)


def heel(subject: P.Subject, hip: Angle, knee: Angle, ankle: Angle) -> tuple[Angle, Angle]:
    """The heel's position (m) from the hip joint, forward and up."""
    shank, foot = hip - knee, hip - knee + ankle
    foot_m = ANKLE_HEIGHT_PER_H * subject.height_m
    x = subject.thigh_m * np.sin(hip) + subject.shank_m * np.sin(shank) + foot_m * np.sin(foot)
    y = -subject.thigh_m * np.cos(hip) - subject.shank_m * np.cos(shank) - foot_m * np.cos(foot)
    return x, y


@functools.cache
def free_stride_m(subject: P.Subject) -> float:
    """The stride of the normative gait on this subject's legs: twice the step at heel strike
    (the landing heel ahead of the other, the other half a stride on)."""
    def heel_x(phase: float) -> float:
        angles = (np.radians(gait.fourier(fit, phase))
                  for fit in (gait.HIP_FIT, gait.KNEE_FIT, gait.ANKLE_FIT))
        return float(heel(subject, *angles)[0])

    return 2 * (heel_x(0.0) - heel_x(0.5))
