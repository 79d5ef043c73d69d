"""The exoskeleton leg's model as TRANSP writes it, the double pendulum of Eqs. 1-4 and the
friction of Eq. 7: one copy, used by the plant as its physics and by the host's controller for
its feed-forward (with its own estimates of the masses and lengths), so the two cannot drift
apart by a transcription slip.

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
``smoothing`` rad/s: Eq. 7 as printed is even in speed, which would push a joint turning
backwards. Table 1 is here as the paper gives it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

G = 9.81
JOINTS = ("hip", "knee", "ankle")
# Table 1 (paper): tau_C [N m], tau_S [N m], theta'_S [rad/s], sigma [N m s/rad]
TABLE1 = {"hip": (2.91, 4.2, 0.01, 6.99), "knee": (2.24, 2.94, 0.01, 4.49),
          "ankle": (2.65, 4.40, 0.02, 4.45)}
Friction = tuple[float, float, float, float]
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
            g: float = G) -> Pair:
    """Eq. 4 (pass ``-g`` for the inverted pendulum of stance)."""
    s12 = math.sin(th1 - th2)
    return ((m1 + m2) * l1 * g * math.sin(th1) + m2 * l2 * g * s12, -m2 * l2 * g * s12)


def energy(m1: float, m2: float, l1: float, l2: float, th: Pair, w: Pair,
           g: float = G) -> float:
    """Kinetic plus potential energy of the pendulum (the test's invariant)."""
    (m11, m12), (_, m22) = mass_matrix(m1, m2, l1, l2, th[1])
    kinetic = 0.5 * (m11 * w[0] ** 2 + 2 * m12 * w[0] * w[1] + m22 * w[1] ** 2)
    potential = -g * ((m1 + m2) * l1 * math.cos(th[0]) + m2 * l2 * math.cos(th[0] - th[1]))
    return kinetic + potential


def friction(params: Friction, w: float, eps: float = 0.002) -> tuple[float, float]:
    """Eq. 7 (odd in speed) and its slope d tau_f / d theta'."""
    tau_c, tau_s, w_s, sigma = params
    sign = math.tanh(w / eps)
    stribeck = math.exp(-((w / w_s) ** 2))
    level = tau_c + (tau_s - tau_c) * stribeck
    slope = (level * (1 - sign * sign) / eps
             - sign * (tau_s - tau_c) * stribeck * 2 * w / (w_s * w_s) + sigma)
    return sign * level + sigma * w, slope


def link_dynamics(m: float, thigh: float, shank: float, stance: bool, q: Sequence[float],
                  w: Sequence[float]) -> tuple[Matrix, Pair, tuple[int, int]]:
    """The pendulum's mass matrix and its Coriolis-plus-gravity torques for one leg (joint
    order hip, knee, ankle; actuators of mass ``m``), and which two joints it spans."""
    if stance:  # inverted, standing on the ankle
        pair, l1, l2, g = (2, 1), shank, thigh, -G
    else:  # hanging from the hip
        pair, l1, l2, g = (0, 1), thigh, shank, G
    th1, th2, w1, w2 = q[pair[0]], q[pair[1]], w[pair[0]], w[pair[1]]
    cor = coriolis(m, l1, l2, th2, w1, w2)
    grav = gravity(m, m, l1, l2, th1, th2, g)
    return mass_matrix(m, m, l1, l2, th2), (cor[0] + grav[0], cor[1] + grav[1]), pair


def dynamics_torque(m: float, thigh: float, shank: float, stance: bool, q: Sequence[float],
                    w: Sequence[float], a: Sequence[float]) -> list[float]:
    """tau_dyn of Eq. 1 per joint: what moving the exoskeleton's links takes (zero for the
    joint outside the phase's pendulum)."""
    mass, bias, (i, j) = link_dynamics(m, thigh, shank, stance, q, w)
    out = [0.0, 0.0, 0.0]
    out[i] = mass[0][0] * a[i] + mass[0][1] * a[j] + bias[0]
    out[j] = mass[1][0] * a[i] + mass[1][1] * a[j] + bias[1]
    return out


def solve2(a: Matrix, b: Pair) -> Pair:
    det = a[0][0] * a[1][1] - a[0][1] * a[1][0]
    return ((b[0] * a[1][1] - a[0][1] * b[1]) / det, (a[0][0] * b[1] - a[1][0] * b[0]) / det)
