"""The inner loops of ``hil-bench decode`` in C (``bench/decode/_speedups.c``, built by the
package build): numbers as text, a chunk's rows of text from their pieces, and plain candump
lines as columns. The C calls the CPython routines behind ``repr``, ``format`` and ``round``,
so it writes what Python writes (``hil_tests/decode/test_speedups.py`` compares them on random
values). Where the C gives way (a text that is not ASCII, a candump line that is not plain, an
integer beyond 64 bits), the general path is Python's.
"""

from __future__ import annotations

import numpy as np

from bench.decode import _speedups

REPR_ROUND9, REPR, FIXED6_W12, FIXED6 = 0, 1, 2, 3  # the float formats of float_texts


def float_texts(values: np.ndarray, mode: int) -> list[str]:
    """Each value as text: ``repr(round(v, 9))`` (REPR_ROUND9), ``repr(v)``,
    ``f"{v:12.6f}"`` or ``f"{v:.6f}"``."""
    result: list[str] = _speedups.float_texts(np.ascontiguousarray(values, dtype=np.float64),
                                              mode)
    return result


def int_texts(values: np.ndarray) -> list[str]:
    """``str(v)`` of each integer value."""
    if values.dtype.kind in "iu":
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
    position, as one text (None where a text is not ASCII: the caller puts the rows together
    with :func:`fill`)."""
    text: str | None = _speedups.rows_text(count, blocks)
    return text


def candump(lines: list[str]) -> tuple[bytes, bytes, bytes, bytes, bytes, bytes, bytes,
                                       list[str]] | None:
    """Plain candump lines as columns (None where any line is not a plain classic data frame:
    the caller's reader takes the lines then)."""
    columns: tuple[bytes, bytes, bytes, bytes, bytes, bytes, bytes, list[str]] | None = (
        _speedups.candump(lines))
    return columns
