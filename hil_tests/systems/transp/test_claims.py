"""TRANSP's claims fail when the behaviour is wrong: a controller that does nothing (its
interaction torque the exo-off one), one that makes it worse, and one that reduces the ankle
most (the paper's ordering inverted). The verdict's limits are the paper's claims in kind, not
numbers chosen to pass; these runs' figures stand in for the walks (docs/transparent.md)."""

from __future__ import annotations

from bench.systems.transp.scenarios import add_claims
from bench.verdict import Verdict

JOINTS = ("hip", "knee", "ankle")
EXO_OFF = {"stats": {"hip": {"rms": 8.26, "peak": 17.1}, "knee": {"rms": 10.38, "peak": 16.7},
                     "ankle": {"rms": 10.51, "peak": 28.3}},
           "deviation": {"hip": 2.2, "knee": 2.7, "ankle": 2.6}}


def scaled(rms: dict[str, float], peak: float = 1.0, bent: float = 1.0) -> dict:
    return {"stats": {j: {"rms": EXO_OFF["stats"][j]["rms"] * rms[j],
                          "peak": EXO_OFF["stats"][j]["peak"] * peak} for j in JOINTS},
            "deviation": {j: EXO_OFF["deviation"][j] * bent for j in JOINTS}}


def judged(powered: dict) -> dict[str, bool | None]:
    verdict = Verdict("transp-walk", {})
    add_claims(verdict, powered, EXO_OFF)
    return {m.name: m.passed for m in verdict.measurements}


def test_the_benchs_own_walk_passes() -> None:
    outcome = judged(scaled({"hip": 0.17, "knee": 0.11, "ankle": 0.33}, 0.4, 0.6))
    assert all(outcome.values()), outcome


def test_a_controller_that_does_nothing_fails_on_hip_and_knee() -> None:
    outcome = judged(scaled({"hip": 1.0, "knee": 1.0, "ankle": 1.0}))
    assert outcome["RMS tau_HRI transparent / exo-off, hip"] is False
    assert outcome["RMS tau_HRI transparent / exo-off, knee"] is False


def test_a_controller_that_makes_it_worse_fails_everywhere() -> None:
    outcome = judged(scaled({"hip": 1.4, "knee": 1.3, "ankle": 1.2}, 1.5, 1.3))
    assert all(passed is False for passed in outcome.values()), outcome


def test_the_ankle_reduced_most_fails_the_papers_ordering() -> None:
    outcome = judged(scaled({"hip": 0.3, "knee": 0.3, "ankle": 0.1}, 0.5, 0.6))
    assert outcome["ankle's ratio over max(hip, knee)"] is False
