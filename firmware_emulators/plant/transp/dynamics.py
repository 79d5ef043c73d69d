"""The exoskeleton leg's dynamics as TRANSP writes them: the double pendulum of Eqs. 1-4 and
the actuator of Eqs. 5-7.

Eqs. 2-4 are the Lagrangian of two weightless links with point masses at their ends, the
second angle relative to the first (the second link's absolute angle is theta1 - theta2); the
bench checks them against an energy balance. In swing the pendulum hangs from the hip
(theta1 = hip flexion, theta2 = knee flexion, m1 = the knee actuator, m2 = the ankle
actuator, l1 = thigh, l2 = shank); in stance it stands on the ankle (theta1 = ankle
dorsiflexion, theta2 = knee flexion, m1 = the knee actuator, m2 = the hip actuator, l1 =
shank, l2 = thigh) and gravity acts the other way, the masses being above the pivot. The
joint outside the pendulum (the ankle in swing, the hip in stance) moves no link mass of the
exoskeleton's own (the foot plate is light; the lumbar frame goes with the wearer's pelvis).

Friction (Eq. 7) with the sign of the speed on its Coulomb and Stribeck terms, smoothed over
``FRICTION_SMOOTHING_RAD_S``: Eq. 7 as printed is even in speed, which would push a joint
turning backwards.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from firmware_emulators.plant.transp import params as P

Matrix = tuple[tuple[float, float], tuple[float, float]]
Pair = tuple[float, float]


def mass_matrix(m1: float, m2: float, l1: float, l2: float, th2: float) -> Matrix:
    """Eq. 2."""
    c2 = math.cos(th2)
    m11 = (m1 + m2) * l1 * l1 + m2 * (2 * l1 * l2 * c2 + l2 * l2)
    m12 = -m2 * (l1 * l2 * c2 + l2 * l2)
    return ((m11, m12), (m12, m2 * l2 * l2))


def coriolis(m2: float, l1: float, l2: float, th2: float, w1: float, w2: float) -> Pair:
    """Eq. 3 times the speeds: C(theta, theta') theta'."""
    h = m2 * l1 * l2 * math.sin(th2)
    return (-2 * h * w2 * w1 + h * w2 * w2, h * w1 * w1)


def gravity(m1: float, m2: float, l1: float, l2: float, th1: float, th2: float,
            g: float = P.G) -> Pair:
    """Eq. 4 (pass ``-g`` for the inverted pendulum of stance)."""
    s12 = math.sin(th1 - th2)
    return ((m1 + m2) * l1 * g * math.sin(th1) + m2 * l2 * g * s12, -m2 * l2 * g * s12)


def energy(m1: float, m2: float, l1: float, l2: float, th: Pair, w: Pair,
           g: float = P.G) -> float:
    """Kinetic plus potential energy of the pendulum (the test's invariant)."""
    (m11, m12), (_, m22) = mass_matrix(m1, m2, l1, l2, th[1])
    kinetic = 0.5 * (m11 * w[0] ** 2 + 2 * m12 * w[0] * w[1] + m22 * w[1] ** 2)
    potential = -g * ((m1 + m2) * l1 * math.cos(th[0]) + m2 * l2 * math.cos(th[0] - th[1]))
    return kinetic + potential


def friction(joint: str, w: float) -> tuple[float, float]:
    """Eq. 7 (odd in speed) and its slope d tau_f / d theta'."""
    tau_c, tau_s, w_s, sigma = P.FRICTION[joint]
    eps = P.FRICTION_SMOOTHING_RAD_S
    sign = math.tanh(w / eps)
    stribeck = math.exp(-((w / w_s) ** 2))
    level = tau_c + (tau_s - tau_c) * stribeck
    slope = (level * (1 - sign * sign) / eps
             - sign * (tau_s - tau_c) * stribeck * 2 * w / (w_s * w_s) + sigma)
    return sign * level + sigma * w, slope


def link_dynamics(subject: P.Subject, stance: bool, q: Sequence[float],
                  w: Sequence[float]) -> tuple[Matrix, Pair, tuple[int, int]]:
    """The pendulum's mass matrix and its Coriolis-plus-gravity torques for one leg (joint
    order hip, knee, ankle), and which two joints it spans."""
    m = P.ACTUATOR_MASS_KG
    if stance:  # inverted, standing on the ankle
        pair, l1, l2, g = (2, 1), subject.shank_m, subject.thigh_m, -P.G
    else:  # hanging from the hip
        pair, l1, l2, g = (0, 1), subject.thigh_m, subject.shank_m, P.G
    th1, th2, w1, w2 = q[pair[0]], q[pair[1]], w[pair[0]], w[pair[1]]
    cor = coriolis(m, l1, l2, th2, w1, w2)
    grav = gravity(m, m, l1, l2, th1, th2, g)
    return mass_matrix(m, m, l1, l2, th2), (cor[0] + grav[0], cor[1] + grav[1]), pair


def solve2(a: Matrix, b: Pair) -> Pair:
    det = a[0][0] * a[1][1] - a[0][1] * a[1][0]
    return ((b[0] * a[1][1] - a[0][1] * b[1]) / det, (a[0][0] * b[1] - a[1][0] * b[0]) / det)
