"""The TRANSP paper's claims about its subjects' gait (§III, Figs. 8-9), judged as claims: which
conditions differ and which do not, and the direction of each difference; never its values as
limits. Paired two-sided t-tests and Shapiro-Wilk on the differences, as the paper does
(SciPy).

A "no difference" claim needs more than p > 0.05 (five subjects with a wide spread would give
that for anything): the paired mean difference must also lie within a margin stated before any
run (docs/transparent.md): 5 % of the parameter's mean without the device for the spatial
parameters, cadence and speed; 1 percentage point of the gait cycle for the temporal ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

CONDITIONS = ("exo_off", "transparent", "no_exo")
MODES = {"exo_off": "exo-off", "transparent": "transparent", "no_exo": "no-exo"}
PAIRS = (("exo_off", "transparent"), ("transparent", "no_exo"), ("exo_off", "no_exo"))
PARAMETERS = ("stride_length_m", "step_height_m", "cadence_steps_min", "speed_m_s",
              "stance_pct", "toe_off_pct", "single_support_pct", "double_support_pct")
TEMPORAL = ("stance_pct", "toe_off_pct", "single_support_pct", "double_support_pct")
SIGNIFICANCE = 0.05
SAME_SHARE, SAME_POINTS = 0.05, 1.0  # the "no difference" margins (the module's docstring)


@dataclass(frozen=True)
class Claim:
    parameter: str
    a: str
    b: str
    kind: str  # "lower": a < b; "higher": a > b; "same": no difference
    paper_p: str
    note: str = ""


def _claims() -> tuple[Claim, ...]:
    out = []
    for param, to_noexo, to_off in (("stride_length_m", "0.129", "0.045"),
                                    ("step_height_m", "0.245", "0.012")):
        out += [Claim(param, "exo_off", "transparent", "lower", to_off),
                Claim(param, "transparent", "no_exo", "same", to_noexo)]
    out += [Claim("cadence_steps_min", "transparent", "no_exo", "lower", "0.015",
                  "the wearer's input per condition (calibrated)"),
            Claim("cadence_steps_min", "exo_off", "transparent", "same", "0.644",
                  "the wearer's input per condition (calibrated)"),
            Claim("speed_m_s", "transparent", "no_exo", "lower", "0.008",
                  "partly by construction: speed = stride x cadence, cadence an input"),
            Claim("speed_m_s", "exo_off", "transparent", "lower", "0.005",
                  "partly by construction, as above")]
    for param, direction in (("stance_pct", "higher"), ("toe_off_pct", "higher"),
                             ("single_support_pct", "lower"), ("double_support_pct", "higher")):
        p = {"stance_pct": "0.885", "toe_off_pct": "0.502", "single_support_pct": "0.756",
             "double_support_pct": "0.420"}[param]
        out += [Claim(param, "exo_off", "transparent", "same", p),
                Claim(param, "transparent", "no_exo", direction, "< 0.001")]
    return tuple(out)


CLAIMS = _claims()


@dataclass(frozen=True)
class Judged:
    claim: Claim
    p: float
    mean_difference: float  # a - b, paired
    margin: float  # for "same"; 0 otherwise
    shapiro_p: float

    @property
    def holds(self) -> bool:
        if self.claim.kind == "same":
            return bool(self.p > SIGNIFICANCE and abs(self.mean_difference) < self.margin)
        sign = -1.0 if self.claim.kind == "lower" else 1.0
        return bool(self.p < SIGNIFICANCE and sign * self.mean_difference > 0)


def margin(parameter: str, no_exo: np.ndarray) -> float:
    return SAME_POINTS if parameter in TEMPORAL else SAME_SHARE * abs(float(np.mean(no_exo)))


def paired(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """The two-sided paired t-test's p, and Shapiro-Wilk's p on the differences (NaN where a
    test cannot be computed: fewer than three subjects; Shapiro-Wilk, differences all
    equal)."""
    from scipy import stats

    differences = np.asarray(a, float) - np.asarray(b, float)
    if len(differences) < 3:
        return float("nan"), float("nan")
    if np.ptp(differences) == 0:  # every subject the same: certain, one way or the other
        return (0.0 if differences[0] else 1.0), float("nan")
    return (float(stats.ttest_rel(a, b).pvalue), float(stats.shapiro(differences).pvalue))


def judge(values: dict[str, dict[str, np.ndarray]]) -> list[Judged]:
    """``values[parameter][condition]``: one number per subject, subjects in the same order."""
    out = []
    for claim in CLAIMS:
        a, b = values[claim.parameter][claim.a], values[claim.parameter][claim.b]
        p, normal = paired(a, b)
        width = margin(claim.parameter, values[claim.parameter]["no_exo"]) \
            if claim.kind == "same" else 0.0
        out.append(Judged(claim, p, float(np.mean(np.asarray(a) - np.asarray(b))), width,
                          normal))
    return out
