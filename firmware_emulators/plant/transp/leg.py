"""One leg: the wearer's three joints and the exoskeleton's, coupled by the cuffs.

Per joint, the wearer tracks the reference gait with an impedance and the reference's own
acceleration as feed-forward, ``I_w a_h = I_w a_r + K_w (q_r - q_h) + B_w (w_r - w_h) + tau_HRI``;
``tau_HRI = K_c (q_e - q_h) + B_c (w_e - w_h)`` is the torque the exoskeleton applies to the
wearer through the cuffs (what a torque sensor in the cuff would read, and what the paper's
tau_sensor - tau_dyn estimates). The exoskeleton: the pendulum of the phase plus each
actuator's J_e and friction, driven by the motors' torque and by -tau_HRI,
``(M(q) + J_e) a_e + C w + G + tau_f(w_e) = k_t N i - tau_HRI``; the strain gauges at each
actuator's output read what the actuator applies to its link, ``tau_sensor = k_t N i - J_e
a_e - tau_f`` (= the link's dynamics + tau_HRI, as TRANSP §II.D has it).

Integration: semi-implicit Euler, the friction's stiff slope near zero speed taken implicitly
(one linear solve per step), so stiction holds a joint without tiny steps.
"""

from __future__ import annotations

import math

from firmware_emulators.plant.gait import STANCE_FRACTION, GaitTable, normative_table
from firmware_emulators.plant.transp import params as P
from firmware_emulators.plant.transp.exo_model import friction, link_dynamics, solve2

Vector = tuple[float, float, float]


class Leg:
    def __init__(self, subject: P.Subject, q0: Vector, impedance: float = 1.0) -> None:
        self.subject = subject
        # the device's own impedance (its actuators' inertia, friction and mass) scaled: 1 is
        # the device; towards 0 it vanishes and the worn leg walks as the free one (tested)
        self.impedance = impedance
        self.q_h, self.w_h = list(q0), [0.0, 0.0, 0.0]
        self.q_e, self.w_e = list(q0), [0.0, 0.0, 0.0]
        self.current = [0.0, 0.0, 0.0]
        self.sensor = [0.0, 0.0, 0.0]
        self.hri = [0.0, 0.0, 0.0]
        self.motor = [0.0, 0.0, 0.0]
        self.inertia = [subject.limb_inertia(j) for j in P.JOINTS]
        self.k_w = P.WEARER_STIFFNESS_NM_PER_RAD_KG * subject.mass_kg
        self.exo = True  # False: the wearer without the device
        self.worn = True  # False: the device on its test stand, nobody in it

    def advance(self, dt: float, ref: tuple[Vector, Vector, Vector], set_current: Vector,
                enabled: bool, stance: bool) -> None:
        """One step: ``ref`` = (angles, speeds, accelerations) of the reference gait."""
        q_r, w_r, a_r = ref
        lag = dt / (P.CURRENT_TIME_CONSTANT_S + dt)
        for j in range(3):
            target = max(-P.CURRENT_LIMIT_A, min(P.CURRENT_LIMIT_A, set_current[j])) \
                if enabled else 0.0
            self.current[j] += lag * (target - self.current[j])
            self.motor[j] = P.TORQUE_CONSTANT_NM_PER_A * P.N * self.current[j]
        if self.exo:
            self.hri = [P.CUFF_STIFFNESS_NM_PER_RAD * (self.q_e[j] - self.q_h[j])
                        + P.CUFF_DAMPING_NM_S_PER_RAD * (self.w_e[j] - self.w_h[j])
                        for j in range(3)] if self.worn else [0.0, 0.0, 0.0]
            self._advance_exo(dt, stance)
            if not self.worn:
                return
        else:  # no exoskeleton: the wearer walks free
            self.hri = [0.0, 0.0, 0.0]
        for j in range(3):
            wearer = (self.k_w * (q_r[j] - self.q_h[j])
                      + self.k_w * P.WEARER_DAMPING_S * (w_r[j] - self.w_h[j]) + self.hri[j])
            self.w_h[j] += dt * (a_r[j] + wearer / self.inertia[j])
            self.q_h[j] += dt * self.w_h[j]

    def _advance_exo(self, dt: float, stance: bool) -> None:
        sub = self.subject
        scale = self.impedance
        mass, bias, (a, b) = link_dynamics(P.ACTUATOR_MASS_KG * scale, sub.thigh_m, sub.shank_m,
                                           stance, self.q_e, self.w_e)
        tau_f, slope = zip(*((scale * f, scale * d) for f, d in (
            friction(P.FRICTION[joint], self.w_e[j], P.FRICTION_SMOOTHING_RAD_S)
            for j, joint in enumerate(P.JOINTS))), strict=True)
        j_e = P.J_E * scale
        drive = [self.motor[j] - self.hri[j] - tau_f[j] for j in range(3)]
        lhs = ((mass[0][0] + j_e + dt * slope[a], mass[0][1]),
               (mass[1][0], mass[1][1] + j_e + dt * slope[b]))
        acc = [0.0, 0.0, 0.0]
        acc[a], acc[b] = solve2(lhs, (drive[a] - bias[0], drive[b] - bias[1]))
        other = 3 - a - b
        acc[other] = drive[other] / (j_e + dt * slope[other])
        for j in range(3):
            w_new = self.w_e[j] + dt * acc[j]
            friction_now = tau_f[j] + slope[j] * (w_new - self.w_e[j])
            self.sensor[j] = self.motor[j] - j_e * acc[j] - friction_now
            self.w_e[j] = w_new
            self.q_e[j] += dt * w_new


def reference(phase: float, stride_s: float, table: GaitTable | None = None,
              stance: float = STANCE_FRACTION) -> tuple[Vector, Vector, Vector]:
    """Angles (rad), speeds and accelerations of the normative gait at ``phase`` of a stride
    lasting ``stride_s`` whose stance lasts ``stance`` of it: the curves' phase is warped,
    smoothly, so that their toe off (62 %) falls there (:func:`warp`)."""
    u, du, ddu = warp(phase, stance)
    h, h1, h2, k, k1, k2, a, a1, a2 = (table or normative_table()).at(u)
    r = math.pi / 180
    w, acc = r * du / stride_s, r / stride_s**2

    def second(d1: float, d2: float) -> float:
        return (d2 * du * du + d1 * ddu) * acc

    return ((h * r, k * r, a * r), (h1 * w, k1 * w, a1 * w),
            (second(h1, h2), second(k1, k2), second(a1, a2)))


def warp(phase: float, stance: float) -> tuple[float, float, float]:
    """``u = p + eps sin(2 pi p) / (2 pi)``, with ``eps`` such that ``u(stance)`` is the curves'
    toe off, and its first two derivatives: periodic, smooth and monotonic for stance within a
    few per cent of 62 %."""
    eps = 2 * math.pi * (STANCE_FRACTION - stance) / math.sin(2 * math.pi * stance)
    angle = 2 * math.pi * phase
    return (phase + eps * math.sin(angle) / (2 * math.pi), 1 + eps * math.cos(angle),
            -2 * math.pi * eps * math.sin(angle))
