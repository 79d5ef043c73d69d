"""The fuzzy profile against profiles computed by hand, and the rule tables against the
paper's Tables 1 and 2 (transcribed here independently of the module's own text)."""

from __future__ import annotations

import math

import pytest

from firmware_emulators.firmware.knee import fuzzy
from firmware_emulators.plant.knee import geometry
from firmware_emulators.plant.knee import params as P

TERMS = ("N", "ZR", "P", "PS", "PM", "PL")
PAPER_SWING = {
    "N": ("VL", "L", "M", "H", "VH", "NA"), "ZR": ("L", "VL", "L", "M", "H", "VH"),
    "P": ("M", "L", "VL", "L", "M", "H"), "PS": ("H", "M", "L", "VL", "L", "M"),
    "PM": ("VH", "H", "M", "L", "VL", "L"), "PL": ("NA", "VH", "H", "M", "L", "VL"),
}
PAPER_STANCE = {
    "N": ("VH", "VH", "VH", "H", "VH", "NA"), "ZR": ("VH", "VH", "H", "M", "H", "VH"),
    "P": ("VH", "H", "H", "M", "M", "H"), "PS": ("H", "M", "M", "M", "M", "M"),
    "PM": ("VH", "H", "M", "M", "M", "M"), "PL": ("NA", "VH", "H", "M", "M", "M"),
}


@pytest.mark.parametrize(("rules", "paper"), [(fuzzy.SWING, PAPER_SWING),
                                              (fuzzy.STANCE, PAPER_STANCE)])
def test_rule_tables_read_back_cell_by_cell(rules, paper):
    assert len(rules) == 34
    for left, row in paper.items():
        for right, cell in zip(TERMS, row, strict=True):
            assert rules.get((left, right), "NA") == cell, (left, right)


EVEN = fuzzy.OutputSets((0.0, 30.0, 60.0, 90.0, 120.0))  # sets that are easy to integrate


def centroid(f, xs=range(-30, 151)) -> float:
    """The centre of area on a 1 mm grid, written out."""
    return sum(f(x) * x for x in xs) / sum(f(x) for x in xs)


def tri(x: float, c: float) -> float:
    return max(0.0, 1 - abs(x - c) / 30)


def test_one_rule_on_a_term_centre():
    # 10 deg is P's centre for both hips: only (P, P) fires, fully: VL, whole on the grid, so
    # its centre of area is its peak (the old grid cut it at 0 and pulled it to 9.7 mm)
    firings = fuzzy.fire(10.0, 10.0, "swing")
    assert [(f.left, f.right, f.output, f.strength) for f in firings] == [("P", "P", "VL", 1.0)]
    assert EVEN.centre_of_area(firings) == pytest.approx(0.0, abs=1e-12)


def test_term_boundaries_fire_one_term_each():
    # 0 deg is exactly ZR, 20 deg exactly PS: (ZR, PS) = M in stance, symmetric about 60 mm
    firings = fuzzy.fire(0.0, 20.0, "stance")
    assert [(f.left, f.right, f.output) for f in firings] == [("ZR", "PS", "M")]
    assert EVEN.centre_of_area(firings) == pytest.approx(60.0)


def test_a_pair_that_reaches_an_na_cell():
    # left -5: N 0.5, ZR 0.5; right 35: PM 0.5, PL 0.5. (N, PL) is NA; the others are
    # (N, PM) VH, (ZR, PM) H, (ZR, PL) VH, all at 0.5: the union is 0 up to 60 mm, rises as
    # (x - 60)/30 to 0.5 at 75 mm, stays at 0.5 to 135 mm and falls to 0 at 150 mm.
    firings = fuzzy.fire(-5.0, 35.0, "swing")
    fired = {(f.left, f.right): (f.output, f.strength) for f in firings}
    assert fired == {("N", "PM"): ("VH", 0.5), ("N", "PL"): (None, 0.5),
                     ("ZR", "PM"): ("H", 0.5), ("ZR", "PL"): ("VH", 0.5)}

    def union(x: float) -> float:
        return max(min(0.5, tri(x, 90)), min(0.5, tri(x, 120)))

    assert EVEN.centre_of_area(firings) == pytest.approx(centroid(union), rel=1e-9)


def test_two_terms_each_between_centres():
    # left 15: P 0.5, PS 0.5; right 2.5: ZR 0.75, P 0.25. Swing: (P, ZR) L 0.5, (P, P) VL 0.25,
    # (PS, ZR) M 0.5, (PS, P) L 0.25; AND is min. Union: max of L and M clipped at 0.5 and VL
    # clipped at 0.25.
    firings = fuzzy.fire(15.0, 2.5, "swing")
    strengths = {(f.left, f.right, f.output): f.strength for f in firings}
    assert strengths == {("P", "ZR", "L"): 0.5, ("P", "P", "VL"): 0.25,
                         ("PS", "ZR", "M"): 0.5, ("PS", "P", "L"): 0.25}

    def union(x: float) -> float:
        return max(min(0.5, tri(x, 30)), min(0.5, tri(x, 60)), min(0.25, tri(x, 0)))

    assert EVEN.centre_of_area(firings) == pytest.approx(centroid(union), rel=1e-9)


def test_uneven_sets_partition_the_axis_between_the_outer_peaks():
    sets = fuzzy.OutputSets((50.0, 70.0, 90.0, 105.0, 115.0))
    inside = (sets.grid >= 50) & (sets.grid <= 115)
    assert sum(sets.table.values())[inside] == pytest.approx(1.0)
    # an outer set is mirrored about its peak: fired alone, it defuzzifies to the peak
    assert sets.centre_of_area((fuzzy.Firing("PM", "N", "VH", 1.0),)) == pytest.approx(115.0)
    with pytest.raises(ValueError, match="five, rising"):
        fuzzy.OutputSets((50.0, 40.0, 90.0, 105.0, 115.0))


def test_no_existing_rule_fired_is_no_centre():
    assert EVEN.centre_of_area((fuzzy.Firing("N", "PL", None, 1.0),)) is None


@pytest.mark.parametrize("angle", [-30.0, -10.0, -3.3, 0.0, 7.5, 19.99, 20.0, 33.0, 40.0, 55.0])
def test_memberships_are_one_or_two_adjacent_terms_summing_to_one(angle):
    terms = fuzzy.memberships(angle)
    assert 1 <= len(terms) <= 2
    assert sum(terms.values()) == pytest.approx(1.0)
    if len(terms) == 2:
        a, b = (TERMS.index(t) for t in terms)
        assert b == a + 1


def test_eq1_round_trip_over_the_whole_stroke():
    for tenth in range(0, 890):
        knee = tenth / 10
        assert geometry.knee_deg(geometry.stroke_mm(knee)) == pytest.approx(knee, abs=1e-9)


def test_eq1_is_the_papers_cosine_law():
    for knee in (0.0, 20.0, 55.0, 80.0):
        theta2 = math.radians(180 - knee)
        length = math.sqrt(P.L1_MM**2 + P.L4_MM**2 - 2 * P.L1_MM * P.L4_MM * math.cos(
            theta2 - math.radians(P.ALPHA_DEG)))
        assert geometry.mount_length_mm(knee) == pytest.approx(length)
    # the walking knee, 0..55 deg, spans about the paper's 60 mm of stroke
    assert 55 <= geometry.stroke_mm(0) - geometry.stroke_mm(55) <= 65
