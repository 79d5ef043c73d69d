"""The networks' DBC files: they load (cantools strict, canmatrix), round-trip, follow the
conventions, fit 60 % worst-case load without a deadline miss, and are what make_dbc.py writes."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import canmatrix.formats
import cantools
import pytest

from bench.contract.e2e import ALIVE, CHECKSUM, protect
from bench.host.checker import FrameChecker
from bench.timing.busload import bus_load

DBC_DIR = Path(__file__).resolve().parents[2] / "dbc"
NETWORKS = ["palexo_left.dbc", "palexo_right.dbc", "knee_exo.dbc", "transparent_exo.dbc"]


def content(db: cantools.database.can.Database) -> list[tuple[object, ...]]:
    return [
        (m.frame_id, m.name, m.length, m.cycle_time, tuple(m.senders), m.is_extended_frame,
         tuple(sorted((s.name, s.start, s.length, s.byte_order, s.is_signed, s.scale, s.offset,
                       s.minimum, s.maximum, s.unit, tuple(sorted((s.choices or {}).items())),
                       s.is_multiplexer, tuple(s.multiplexer_ids or ()),
                       s.multiplexer_signal or "")
                      for s in m.signals)))
        for m in sorted(db.messages, key=lambda m: m.frame_id)
    ]


@pytest.mark.parametrize("name", NETWORKS)
def test_loads_strictly_with_cantools_and_canmatrix(name: str) -> None:
    db = cantools.database.load_file(DBC_DIR / name, strict=True)
    assert db.messages and db.nodes
    matrices = canmatrix.formats.loadp(str(DBC_DIR / name))
    [matrix] = matrices.values()
    assert len(matrix.frames) == len(db.messages)


@pytest.mark.parametrize("name", NETWORKS)
def test_round_trips_through_the_cantools_writer(name: str, tmp_path: Path) -> None:
    db = cantools.database.load_file(DBC_DIR / name, strict=True)
    again = tmp_path / name
    again.write_text(db.as_dbc_string())
    assert content(cantools.database.load_file(again, strict=True)) == content(db)


def test_committed_files_are_what_the_generator_writes(tmp_path: Path) -> None:
    spec = importlib.util.spec_from_file_location("make_dbc", DBC_DIR / "make_dbc.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.main(tmp_path)
    for name in NETWORKS:
        assert (tmp_path / name).read_text() == (DBC_DIR / name).read_text(), name


@pytest.mark.parametrize("name", NETWORKS)
def test_conventions(name: str) -> None:
    db = cantools.database.load_file(DBC_DIR / name, strict=True)
    nodes = {n.name for n in db.nodes}
    for m in db.messages:
        assert m.senders and set(m.senders) <= nodes, m.name
        names = {s.name for s in m.signals}
        for s in m.signals:
            assert s.minimum is not None and s.maximum is not None, (m.name, s.name)
        if m.name.startswith("Heartbeat_"):
            assert m.cycle_time == 100 and m.signals[0].choices
        elif m.cycle_time:  # cyclic control and sensor traffic is protected
            assert {ALIVE, CHECKSUM} <= names, m.name
            checksum = next(s for s in m.signals if s.name == CHECKSUM)
            assert checksum.start == 8 * (m.length - 1) and checksum.length == 8


@pytest.mark.parametrize("name", NETWORKS)
def test_worst_case_load_is_at_most_60_percent_with_no_deadline_miss(name: str) -> None:
    result = bus_load(DBC_DIR / name)
    assert result.load <= 0.60 and not result.misses, (result.load, result.misses)


@pytest.mark.parametrize("name", NETWORKS)
def test_frames_built_by_the_conventions_pass_the_checker(name: str) -> None:
    import can

    db = cantools.database.load_file(DBC_DIR / name, strict=True)
    checker = FrameChecker(db)
    for t_ms in range(200):  # 0.2 s of every cyclic message, each on its own cycle
        for m in db.messages:
            if not m.cycle_time or t_ms % m.cycle_time:
                continue
            values = {s.name: max(s.minimum, 0) for s in m.signals
                      if s.name not in (ALIVE, CHECKSUM)
                      and 0 in (s.multiplexer_ids or [0])}  # multiplexer 0's signals
            data = protect(m, values, t_ms // m.cycle_time)
            checker.on_message_received(can.Message(
                timestamp=t_ms / 1000, arbitration_id=m.frame_id, is_extended_id=False,
                data=data))
    assert checker.report.frames > 0 and checker.report.passed, checker.report.examples[:3]


def test_a_signal_cantools_drops_is_found_though_every_message_parsed(tmp_path: Path) -> None:
    """A file cut after a signal's unit, before its receivers: cantools drops that signal
    without a word; every message parsed, so only the signal count finds it."""
    from bench.contract.dbc import load_dbc
    from bench.errors import ConfigError

    path = tmp_path / "cut.dbc"
    path.write_text('VERSION ""\n\nNS_ :\n\nBS_:\n\nBU_: A\n\n'
                    'BO_ 256 First: 8 A\n SG_ X : 0|8@1+ (1,0) [0|0] "" A\n\n'
                    'BO_ 257 Second: 8 A\n SG_ Y : 0|8@1+ (1,0) [0|0] "" A\n'
                    ' SG_ Z : 8|8@1+ (1,0) [0|0] ""\n\n')
    with pytest.raises(ConfigError, match="parses only partly: 2 of 2 messages and 2 of 3 "
                                          "signals"):
        load_dbc(path)
