"""The C speedups of ``hil-bench decode`` write what Python writes, character for character
(numbers in every format, a chunk's rows in their places), and read plain candump lines as
python-can does. Python's own ``repr``, ``round`` and ``format`` are the answers here."""

from __future__ import annotations

import io
import math

import can
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bench.decode import speedups
from bench.decode.candump_arrays import _plain, parse
from bench.decode.text_arrays import read_halving

MODES = (speedups.REPR_ROUND9, speedups.REPR, speedups.FIXED6_W12, speedups.FIXED6)
EDGES = [0.0, -0.0, 1.0, -1.5, 0.1, 12.300000000000001, 1e-05, 1.23456789012e-7, 5e-10,
         -5e-10, 1e16, 1.5e300, -2.5e-300, 123456789.123456789, 2.0**53, math.inf, -math.inf,
         math.nan, 0.0000000005, 0.0000000015, 999999.9999999999]


def python_float_texts(values: np.ndarray, mode: int) -> list[str]:
    """What Python writes for each value in ``mode``: the answer the C must give."""
    items = values.tolist()
    if mode == speedups.REPR_ROUND9:
        return [repr(round(v, 9)) for v in items]
    if mode == speedups.REPR:
        return list(map(repr, items))
    return list(map(("{:12.6f}" if mode == speedups.FIXED6_W12 else "{:.6f}").format, items))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=50),
       st.sampled_from(MODES))
def test_floats_are_written_as_python_writes_them(values: list[float], mode: int) -> None:
    array = np.array(values + EDGES, dtype=np.float64)
    assert speedups.float_texts(array, mode) == python_float_texts(array, mode)


def test_the_round9_texts_are_pythons_on_the_edges() -> None:
    array = np.array(EDGES)
    assert speedups.float_texts(array, speedups.REPR_ROUND9) == [
        repr(round(v, 9)) for v in EDGES]
    assert speedups.float_texts(array[:3], speedups.FIXED6_W12) == [
        f"{v:12.6f}" for v in EDGES[:3]]


def test_fill_refuses_parts_that_do_not_fit_the_columns() -> None:
    assert speedups.fill(["<", "|", ">"], [["a", "%s"], ["1", "2"]]) == ["<a|1>", "<%s|2>"]
    with pytest.raises(ValueError):
        speedups.fill(["a", "b"], [["x"], ["y"]])  # one part short
    with pytest.raises(ValueError):
        speedups.fill(["a", "b", "c"], [["x"], ["y", "z"]])  # ragged


def plain_lines() -> st.SearchStrategy[str]:
    """candump lines, nearly all of them plain, some only nearly so."""
    hexes = st.binary(max_size=8).map(lambda b: b.hex().upper())
    ident = st.one_of(st.integers(0, 0x7FF).map("{:03X}".format),
                      st.integers(0, 0x1FFFFFFF).map("{:08X}".format),
                      st.integers(0, 0xF).map("{:X}".format))
    stamp = st.one_of(st.floats(0, 2e9).map("{:.6f}".format), st.integers(0, 99).map(str),
                      st.sampled_from(["1e5", "1_0.5", ".5", "5.", "-1.0", "0000.100"]))
    spaces = st.sampled_from([" ", " ", " ", "  "])
    return st.builds(lambda t, s1, ch, s2, i, d, rx, end: f"({t}){s1}{ch}{s2}{i}#{d}{rx}{end}",
                     stamp, spaces, st.sampled_from(["0", "can0", "vcan1", "01", "x(1)"]),
                     spaces, ident, hexes, st.sampled_from(["", " R", " T", " t", "  r"]),
                     st.sampled_from(["\n", "\n", "\r\n"]))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(plain_lines(), min_size=1, max_size=60))
def test_plain_candump_lines_are_read_in_c_as_python_can_reads_them(lines: list[str]) -> None:
    expected = list(can.CanutilsLogReader(io.StringIO("".join(lines))))
    frames = parse(lines)
    assert len(frames) == len(expected)
    for i, msg in enumerate(expected):
        assert frames.stamps[i] == msg.timestamp
        assert (frames.can_ids[i], frames.extended[i], frames.rx[i], frames.dlc[i]) == (
            msg.arbitration_id, msg.is_extended_id, msg.is_rx, msg.dlc)
        assert bytes(frames.payloads[i, :msg.dlc]) == bytes(msg.data)
        assert frames.names is not None and frames.names[i] == str(msg.channel)
    by_c = _plain(lines)
    if by_c is not None:  # read in C: the same columns as the Python reader's
        by_python = read_halving(lines, str.split, lambda block, parts: None, parse_slowly)
        for name in ("stamps", "can_ids", "extended", "rx", "dlc", "payloads", "names"):
            assert np.array_equal(getattr(by_c, name), getattr(by_python, name)), name


def parse_slowly(lines: list[str]) -> object:
    from bench.decode.candump_arrays import _through_python_can

    return _through_python_can(lines)


def test_plain_lines_are_the_common_case_read_in_c() -> None:
    lines = ["(1.000000) can0 123#DEADBEEF\n", "(1.000100) can0 1FFFFFFF#00 T\n"]
    frames = _plain(lines)
    assert frames is not None
    assert list(parse(lines).can_ids) == [0x123, 0x1FFFFFFF]
    assert _plain(["(1.0) can0 123#R\n"]) is None  # remote: the Python reader's
    assert _plain(["(1.0) can0 20000080#00\n"]) is None  # an error frame: python-can's


@settings(max_examples=100, deadline=None)
@given(st.lists(st.integers(-(2**63), 2**63 - 1), max_size=40),
       st.lists(st.integers(0, 2**64 - 1), max_size=40))
def test_integers_are_written_as_str_writes_them(signed: list[int], unsigned: list[int]) -> None:
    for values in (np.array(signed, dtype=np.int64), np.array(unsigned, dtype=np.uint64),
                   np.array(signed, dtype=np.int64)[::2]):  # a strided view too
        assert speedups.int_texts(values) == [str(v) for v in values.tolist()]


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.integers(1, 6), st.integers(0, 3)), min_size=1, max_size=4),
       st.data())
def test_a_chunks_text_is_its_rows_in_their_places(shapes: list[tuple[int, int]],
                                                    data: st.DataObject) -> None:
    # blocks of rows (numbers in every format, texts) written where their positions say, as
    # the rows filled one at a time and put in order would be
    count = sum(rows for rows, _ in shapes)
    order = data.draw(st.permutations(range(count)))
    blocks, expected, at = [], [""] * count, 0
    for rows, width in shapes:
        positions = np.array(order[at:at + rows], dtype=np.int64)
        at += rows
        parts = data.draw(st.lists(st.text("ab :{}\n", max_size=4), min_size=width + 2,
                                   max_size=width + 2))
        cells: list[object] = [data.draw(st.lists(st.text("xy%1", max_size=3), min_size=rows,
                                                  max_size=rows))]
        for _ in range(width):
            kind = data.draw(st.sampled_from(["float", "int", "uint"]))
            if kind == "float":
                values = np.array(data.draw(st.lists(st.floats(allow_nan=False), min_size=rows,
                                                     max_size=rows)))
                cells.append((values, data.draw(st.sampled_from(MODES))))
            else:
                dtype = np.int64 if kind == "int" else np.uint64
                low = -(2**63) if kind == "int" else 0
                values = np.array(data.draw(st.lists(st.integers(low, 2**63 - 1),
                                                     min_size=rows, max_size=rows)), dtype)
                cells.append((values, -1))
        texts = [c if isinstance(c, list) else  # Python's own formatting: an independent answer
                 ([str(v) for v in c[0].tolist()] if c[1] == -1
                  else python_float_texts(*c)) for c in cells]
        for position, line in zip(positions, speedups.fill(parts, texts), strict=True):
            expected[position] = line
        blocks.append((positions, parts, cells))
    text = speedups.rows_text(count, blocks)  # type: ignore[arg-type]
    assert text == "".join(expected)


def test_a_chunks_text_gives_way_where_a_text_is_not_ascii_or_a_row_is_missing() -> None:
    assert speedups.rows_text(1, [(np.array([0]), ["", "°\n"], [["x"]])]) is None
    with pytest.raises(ValueError, match="no block writes"):
        speedups.rows_text(2, [(np.array([0]), ["", ""], [["x"]])])
    with pytest.raises(ValueError, match="taken twice"):
        speedups.rows_text(2, [(np.array([0, 0]), ["", ""], [["x", "y"]])])
