"""The paper's gait claims judged on hand-made samples: the paired two-sided t-test's p
against the t distribution computed here, and each claim's rule (a direction and p < 0.05; a
"no difference" that needs both p > 0.05 and a difference inside its margin)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from bench.systems.transp import gait_claims as C

A = np.array([1.10, 1.25, 1.18, 1.32, 1.21])


def by_hand(a: np.ndarray, b: np.ndarray) -> float:
    d = a - b
    t = d.mean() / (d.std(ddof=1) / math.sqrt(len(d)))
    return float(2 * stats.t.sf(abs(t), len(d) - 1))


@pytest.mark.parametrize("shift", [[0.01, 0.03, -0.02, 0.02, 0.0], [0.1, 0.12, 0.09, 0.11, 0.1],
                                   [-0.3, 0.2, 0.05, -0.1, 0.4]])
def test_the_paired_p_is_the_two_sided_t_distributions(shift):
    b = A - np.array(shift)
    p, normal = C.paired(A, b)
    assert p == pytest.approx(by_hand(A, b), rel=1e-9)
    assert 0 < normal <= 1


def test_differences_all_equal_are_certain_and_three_subjects_are_the_least():
    assert C.paired(A, A - 0.05)[0] == 0.0
    assert C.paired(A, A)[0] == 1.0
    assert math.isnan(C.paired(A[:2], A[:2] - 1)[0])


def values(param: str, exo_off, transparent, no_exo) -> dict[str, dict[str, np.ndarray]]:
    """Every parameter equal in every condition but ``param``."""
    out = {p: {c: A.copy() for c in C.CONDITIONS} for p in C.PARAMETERS}
    out[param] = {"exo_off": np.asarray(exo_off), "transparent": np.asarray(transparent),
                  "no_exo": np.asarray(no_exo)}
    return out


def held(judged, parameter, a, b) -> bool:
    return next(j.holds for j in judged if (j.claim.parameter, j.claim.a, j.claim.b) == (
        parameter, a, b))


def test_a_shorter_stride_unpowered_holds_the_longer_one_does_not():
    noise = np.array([0.01, -0.01, 0.02, 0.0, -0.02])
    shorter = C.judge(values("stride_length_m", A - 0.1 + noise, A, A + noise / 2))
    assert held(shorter, "stride_length_m", "exo_off", "transparent")
    longer = C.judge(values("stride_length_m", A + 0.1 + noise, A, A + noise / 2))
    assert not held(longer, "stride_length_m", "exo_off", "transparent")


def test_no_difference_needs_p_above_005_and_a_small_difference():
    noise = np.array([0.03, -0.05, 0.04, -0.02, 0.01])
    # transparent vs no-exo: mean difference 0.002 m, well within 5 % of 1.21 m, p large
    same = C.judge(values("stride_length_m", A - 0.2, A + noise, A))
    assert held(same, "stride_length_m", "transparent", "no_exo")
    # a 9 cm difference hidden in a wide spread: p > 0.05, but not "no difference"
    wide = np.array([0.5, -0.4, 0.6, -0.3, 0.05])
    hidden = C.judge(values("stride_length_m", A - 0.2, A + 0.09 + wide, A))
    judged = next(j for j in hidden if (j.claim.parameter, j.claim.b) == ("stride_length_m",
                                                                          "no_exo"))
    assert judged.p > 0.05 and not judged.holds
    # a consistent 1 % difference: inside the margin, but p says it is there
    consistent = C.judge(values("stride_length_m", A - 0.2, A * 1.01, A))
    assert not held(consistent, "stride_length_m", "transparent", "no_exo")


def test_the_temporal_margin_is_one_point_of_the_cycle():
    stance = np.array([62.0, 62.5, 61.8, 62.2, 62.4])
    jitter = np.array([0.3, -0.2, 0.1, -0.4, 0.2])
    judged = C.judge(values("stance_pct", stance + jitter, stance, stance - 1.5 + jitter / 3))
    assert held(judged, "stance_pct", "exo_off", "transparent")
    assert held(judged, "stance_pct", "transparent", "no_exo")  # stance longer with the device
    judged = C.judge(values("stance_pct", stance + 1.2 + jitter * 4, stance, stance - 1.5))
    assert not held(judged, "stance_pct", "exo_off", "transparent")


def test_every_claim_of_the_paper_is_there_once():
    keys = [(c.parameter, c.a, c.b) for c in C.CLAIMS]
    assert len(keys) == len(set(keys)) == 16
    assert {c.parameter for c in C.CLAIMS} == set(C.PARAMETERS)


def test_three_subjects_are_enough_for_a_test():
    p, _ = C.paired(A[:3], A[:3] - np.array([0.1, 0.3, 0.2]))
    assert 0 < p < 1


def test_the_margins_edges():
    # a mean difference of exactly the temporal margin (1 point) is not "no difference",
    # however large p is (binary-exact differences: mean 1.0, p about 0.2)
    stance = np.array([62.0, 62.5, 61.75, 62.25, 62.5])
    differences = np.array([1.5, 0.5, 3.0, -1.0, 1.0])
    judged = C.judge(values("stance_pct", stance + differences, stance, stance - 2))
    exact = next(j for j in judged if (j.claim.parameter, j.claim.a) == ("stance_pct",
                                                                         "exo_off"))
    assert exact.mean_difference == 1.0 and exact.p > 0.05 and not exact.holds
    # the spatial margin is 5 % *of* the NoExo mean (6 cm of 1.21 m): a noisy 5 cm passes
    noisy = 0.05 + np.array([0.3, -0.3, 0.2, -0.2, 0.0])
    judged = C.judge(values("stride_length_m", A - 0.2, A + noisy, A))
    assert held(judged, "stride_length_m", "transparent", "no_exo")
