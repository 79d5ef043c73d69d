"""The inner loops of ``hil-bench decode``: numbers as text, a chunk's rows of text from their
pieces, and plain candump lines as columns. In C where the package was built with its extension
(``bench/decode/_speedups.c``, built by ``pip install`` where a C compiler is found), else
in Python here. Both write the same characters (the C calls the CPython routines behind
``repr``, ``format`` and ``round``; ``hil_tests/decode/test_speedups.py`` compares them on
random values), so only the speed depends on the build.
"""

from __future__ import annotations

from itertools import repeat

import numpy as np

try:
    from bench.decode import _speedups
except ImportError:  # built without a C compiler: the Python below
    _speedups = None  # type: ignore[assignment]

BUILT = _speedups is not None
REPR_ROUND9, REPR, FIXED6_W12, FIXED6 = 0, 1, 2, 3  # the float formats of float_texts


def float_texts(values: np.ndarray, mode: int) -> list[str]:
    """Each value as text: ``repr(round(v, 9))`` (REPR_ROUND9), ``repr(v)``,
    ``f"{v:12.6f}"`` or ``f"{v:.6f}"``."""
    values = np.ascontiguousarray(values, dtype=np.float64)
    if _speedups is not None:
        return _speedups.float_texts(values, mode)
    return python_float_texts(values, mode)


def python_float_texts(values: np.ndarray, mode: int) -> list[str]:
    items = values.tolist()
    if mode == REPR_ROUND9:
        return _round9(items)
    if mode == REPR:
        return list(map(repr, items))
    return list(map(("{:12.6f}" if mode == FIXED6_W12 else "{:.6f}").format, items))


def _round9(values: list[float]) -> list[str]:
    """``repr(round(v, 9))`` for each value. Where ``repr(v)`` already has at most nine
    decimals and no exponent, ``round(v, 9) == v`` (that decimal is within half an ulp of
    ``v``, so the nearest nine-decimal number is too), and only the others are rounded."""
    texts = list(map(repr, values))
    size = len(texts)
    dots = np.fromiter(map(str.find, texts, repeat(".")), np.int64, size)
    exponents = np.fromiter(map(str.find, texts, repeat("e")), np.int64, size)
    lengths = np.fromiter(map(len, texts), np.int64, size)
    for i in np.flatnonzero((exponents >= 0) | ((dots >= 0) & (lengths - dots > 10))).tolist():
        texts[i] = repr(round(values[i], 9))
    return texts


def int_texts(values: np.ndarray) -> list[str]:
    """``str(v)`` of each integer value."""
    if _speedups is not None and values.dtype.kind in "iu":
        wide = np.int64 if values.dtype.kind == "i" else np.uint64
        return _speedups.int_texts(np.ascontiguousarray(values, dtype=wide))
    return list(map(str, values.tolist()))


def fill(parts: list[str], columns: list[list[str]]) -> list[str]:
    """Per row, ``parts[0] + columns[0][i] + parts[1] + ... + parts[-1]`` (in Python: where
    :func:`rows_text` gives way, a text that is not ASCII, which is rare)."""
    if len(parts) != len(columns) + 1:
        raise ValueError("fill needs one more part than columns")
    template = "%s".join(part.replace("%", "%%") for part in parts)
    return list(map(template.__mod__, zip(*columns, strict=True)))


Cell = list[str] | tuple[np.ndarray, int]  # texts, or numbers: a float format or -1 (ints)


def rows_text(count: int, blocks: list[tuple[np.ndarray, list[str], list[Cell]]]
              ) -> str | None:
    """The ``count`` rows of every block ``(positions, parts, columns)``, each at its
    position, as one text (C only: None where not built or where a text is not ASCII, and
    the caller puts the rows together with :func:`fill`)."""
    return None if _speedups is None else _speedups.rows_text(count, blocks)


def candump(lines: list[str]) -> tuple[bytes, bytes, bytes, bytes, bytes, bytes, bytes,
                                       list[str]] | None:
    """Plain candump lines as columns (C only; None where not built, or where any line is
    not a plain classic data frame: the caller's reader takes the lines then)."""
    return None if _speedups is None else _speedups.candump(lines)
