"""The gait's Fourier series in C (firmware_emulators/plant/_gait.c) gives, to the bit, what its
Python did: the reference below is that Python, kept as the oracle."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from firmware_emulators.plant import gait
from firmware_emulators.plant._gait import fourier_derivatives


def python_series(coefficients: np.ndarray, cycle_phase: float,
                  order: int = 2) -> tuple[float, ...]:
    """The series as gait.py computed it before it was C (2026-12-25)."""
    angle = 2 * math.pi * cycle_phase
    values = coefficients.tolist()
    out = [values[0]] + [0.0] * order
    for n in range(1, (len(values) - 1) // 2 + 1):
        a, b = values[2 * n - 1], values[2 * n]
        c, s = math.cos(n * angle), math.sin(n * angle)
        w = 2 * math.pi * n
        out[0] += a * c + b * s
        if order >= 1:
            out[1] += w * (-a * s + b * c)
        if order >= 2:
            out[2] += -w * w * (a * c + b * s)
    return tuple(out)


def bits(values: tuple[float, ...]) -> bytes:
    return struct.pack(f"<{len(values)}d", *values)


@pytest.mark.parametrize("fit", [gait.HIP_FIT, gait.KNEE_FIT, gait.ANKLE_FIT],
                         ids=["hip", "knee", "ankle"])
@pytest.mark.parametrize("order", [0, 1, 2])
def test_the_normative_curves_to_the_bit(fit: np.ndarray, order: int) -> None:
    for k in range(4097):  # the TRANSP table's phases, and a few past the cycle
        phase = k / 4096 * 1.25
        assert bits(fourier_derivatives(fit, phase, order)) == bits(
            python_series(fit, phase, order)), (phase, order)


@settings(max_examples=300, deadline=None)
@given(coefficients=st.lists(st.floats(-1e3, 1e3), min_size=1, max_size=25).filter(
    lambda c: len(c) % 2 == 1), phase=st.floats(-3.0, 3.0), order=st.integers(0, 2))
def test_any_series_to_the_bit_from_any_sequence(coefficients: list[float], phase: float,
                                                 order: int) -> None:
    expected = bits(python_series(np.array(coefficients), phase, order))
    for given_as in (np.array(coefficients), coefficients, tuple(coefficients)):
        assert bits(fourier_derivatives(given_as, phase, order)) == expected


def test_what_it_refuses() -> None:
    with pytest.raises(ValueError, match="pairs"):
        fourier_derivatives([1.0, 2.0], 0.5)
    with pytest.raises(ValueError, match="order 3"):
        fourier_derivatives(gait.HIP_FIT, 0.5, 3)
    with pytest.raises(TypeError):
        fourier_derivatives(["a"], 0.5)
    strided = np.arange(26, dtype=float)[::2]  # (not contiguous: read item by item)
    assert bits(fourier_derivatives(strided, 0.3)) == bits(python_series(strided, 0.3))
    assert gait.fourier(gait.KNEE_FIT, 0.7) == python_series(gait.KNEE_FIT, 0.7, 0)[0]
