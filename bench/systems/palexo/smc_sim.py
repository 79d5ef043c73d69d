"""The SMC simulation of PALEXO Fig. 11/12, through the firmware's own control law
(:class:`~firmware_emulators.firmware.palexo.control.SlidingMode`): ``x_d = sin t``, the
paper's true and nominal cylinder parameters and disturbance ``d(t) = 0.1 cos(5t + pi/2) +
0.02``. The law runs at 1 kHz (zero-order hold), the plant is integrated at 0.1 ms.

The paper gives eta, k and the disturbance bounds but not c or Eq. 34's boundary layer.
Eq. 25 runs as the paper writes it, with sgn(s) (``delta = 0``); Eq. 34's ``delta`` is the
thinnest layer the 1 kHz loop holds without chattering (:func:`thinnest_layer`), and ``c = 12``
(chosen once, for the old law, to land on the paper's 3.8 mm with a boundary layer Eq. 25 does
not have: docs/palexo.md). The run starts on the reference (``x = 0``, ``x' = 1``). The
verdict judges the paper's claims as comparisons of the two runs, not its numbers.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from bench.systems.request import RunRequest
from bench.verdict import Verdict
from firmware_emulators.firmware.palexo.control import Nominal, SlidingMode, SmcGains

TRUE = (1.5, 0.1, 5.0, 15.0)  # M, B, f, G
NOMINAL = Nominal(1.4, 0.15, 3.0, 14.0)
C = 12.0
CONTROL_DT = 1e-3


def thinnest_layer(gains: SmcGains, nominal: Nominal, period_s: float) -> float:
    """The smallest ``delta`` with which the sampled law does not chatter: inside the layer
    ``s' = -lam s`` with ``lam = (eta + d1 / M) / delta + k``, and a zero-order hold of period
    ``T`` takes ``s`` across zero (a sign flip each period) once ``lam T > 1``."""
    d1 = (gains.d_upper - gains.d_lower) / 2
    return (gains.eta + d1 / nominal.mass) * period_s / (1 - gains.k * period_s)


WITHOUT = SmcGains(c=C, eta=2.2, k=10.0, d_lower=-0.12, d_upper=0.12, delta=0.0)  # Eq. 25
_WITH = SmcGains(c=C, eta=2.2, k=10.0, d_lower=-0.05, d_upper=0.05, k1=1000.0, k2=200.0)
WITH = replace(_WITH, delta=thinnest_layer(_WITH, NOMINAL, CONTROL_DT))  # Eq. 34


@dataclass
class SmcResult:
    t: np.ndarray
    error_mm: np.ndarray
    d_estimate: np.ndarray
    disturbance: np.ndarray


def disturbance(t: float) -> float:
    return 0.1 * math.cos(5 * t + math.pi / 2) + 0.02


def simulate(observer: bool, duration_s: float = 10.0, control_dt: float = CONTROL_DT,
             plant_dt: float = 1e-4) -> SmcResult:
    law = SlidingMode(NOMINAL, WITH if observer else WITHOUT, observer)
    mass, damping, friction, gravity = TRUE
    x, v = 0.0, 1.0
    sub = round(control_dt / plant_dt)
    n = round(duration_s / control_dt)
    out = np.zeros((4, n))
    for i in range(n):
        t = i * control_dt
        e, e_dot = math.sin(t) - x, math.cos(t) - v
        u = law.step(control_dt, e, e_dot, v, -math.sin(t))
        out[:, i] = (t, e * 1000, law.d_estimate, disturbance(t))
        for j in range(sub):
            tj = t + j * plant_dt
            a = (u - damping * v - friction - gravity - disturbance(tj)) / mass
            v += a * plant_dt
            x += v * plant_dt
    return SmcResult(*out)


def steady(result: SmcResult) -> np.ndarray:
    return result.error_mm[result.t >= result.t[-1] / 2]


SIMULATED_S = 10.0  # palexo-smc-sim's default: five periods of x_d = sin t


def smc_simulation(request: RunRequest, observer: str = "on") -> Verdict:
    """Fig. 11/12: the firmware's law against the paper's plant, no network (of the request
    only its bus time is read). Both runs are made; ``observer`` says which one's numbers are
    shown first."""
    duration_s = request.seconds(SIMULATED_S)
    started = time.perf_counter()
    runs = {"off": simulate(False, duration_s), "on": simulate(True, duration_s)}
    verdict = Verdict("palexo-smc-sim", {"observer": observer}, bus_s=duration_s,
                      wall_s=time.perf_counter() - started)
    paper = {"off": ("about 3.8 mm", "above 3, about 3.5 mm", ""),
             "on": ("about 2.4 mm", "about 0", "about 0.12 mm")}
    for which in (observer, "off" if observer == "on" else "on"):
        result, (max_note, mean_note, amp_note) = runs[which], paper[which]
        late = steady(result)
        label = "with the observer" if which == "on" else "without the observer"
        verdict.add(f"max tracking error, {label}", np.abs(result.error_mm).max(), "mm",
                    note=f"paper: {max_note}")
        verdict.add(f"steady error (mean), {label}", float(np.mean(late)), "mm",
                    note=f"paper: {mean_note}")
        verdict.add(f"steady error amplitude, {label}", float(np.ptp(late)) / 2, "mm",
                    note=f"paper: {amp_note}" if amp_note else "")
    off, on = steady(runs["off"]), steady(runs["on"])
    verdict.add("max error with the observer over without",
                np.abs(runs["on"].error_mm).max() / np.abs(runs["off"].error_mm).max(), "",
                0.0, 1.0, note="the observer tracks better (paper: 2.4 / 3.8 = 0.63)")
    settled = [np.abs(runs[w].error_mm[runs[w].t >= 1.0]).max() for w in ("on", "off")]
    verdict.add("max error after the first second, with the observer over without",
                settled[0] / settled[1], "",
                note="information: the observer's whole-run max is its first 0.2 s, while it "
                     "learns the model's 3 N; Eq. 25's sgn(s) has the authority at once")
    verdict.add("steady error amplitude with the observer over without",
                float(np.ptp(on)) / float(np.ptp(off)), "", 0.0, 1.0,
                note="Eq. 34's layer takes the jitter out (the paper's reason for it)")
    verdict.add("steady mean error with the observer over without",
                abs(float(np.mean(on))) / abs(float(np.mean(off))), "", 0.0, 0.1,
                note="the observer removes the standing error (paper: swings about 0)")
    late = runs["on"].t >= duration_s / 2
    offset = float(np.mean(runs["on"].d_estimate[late] - runs["on"].disturbance[late]))
    model_error = (TRUE[2] - NOMINAL.friction) + (TRUE[3] - NOMINAL.gravity)
    verdict.add("observer estimate minus injected disturbance (mean)", offset, "",
                0.9 * model_error, 1.1 * model_error,
                note=f"the model's errors in f and G, {model_error:g} (paper: about 3)")
    return verdict
