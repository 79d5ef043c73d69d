"""The kernel's BLF log (objects made in C, containers in ``bench/bus/server/blf_file.py``) is
the file python-can's BLFWriter writes for the same messages, byte for byte: frames standard and
extended, remote, every DLC, error frames, bus times with python-can's float arithmetic, and
more than one log container."""

from __future__ import annotations

from pathlib import Path

import can
from can.io import blf
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.bus.server._core import Frame
from bench.bus.server.blf_file import CONTAINER, BlfFile
from bench.units import NS_PER_S

frames = st.lists(st.tuples(
    st.integers(0, 3),  # line index
    st.integers(0, 2_000_000_000),  # gap to the previous frame's end, ns
    st.booleans(), st.booleans(), st.booleans(),  # extended, remote, error frame
    st.integers(0, 0x1FFFFFFF), st.integers(0, 8), st.binary(min_size=8, max_size=8)),
    max_size=60)


def write_both(tmp_path: Path, stream: list[tuple], repeat: int = 1) -> tuple[bytes, bytes]:
    ours = BlfFile(tmp_path / "ours.blf")
    theirs = can.BLFWriter(str(tmp_path / "theirs.blf"))
    theirs.start_timestamp = 0.0  # as the kernel's log had it: bus time from 0
    t = 0
    for _ in range(repeat):
        for line, gap, extended, remote, error, any_id, dlc, data in stream:
            t += gap
            can_id = any_id if extended else any_id & 0x7FF
            if error:
                ours.objects.append(line + 1, t, None)
                theirs(can.Message(timestamp=t / NS_PER_S, is_error_frame=True, channel=line))
                continue
            frame = Frame(can_id, 0, dlc, data, extended, remote, 0, None, "s", 0)
            ours.objects.append(line + 1, t, frame)
            theirs(can.Message(timestamp=t / NS_PER_S, arbitration_id=can_id,
                               is_extended_id=extended, is_remote_frame=remote, dlc=dlc,
                               data=b"" if remote else data[:dlc], channel=line, is_rx=True))
        ours.flush()
    ours.close()
    theirs.stop()
    return (tmp_path / "ours.blf").read_bytes(), (tmp_path / "theirs.blf").read_bytes()


@settings(max_examples=60, deadline=None)
@given(stream=frames)
def test_a_run_of_frames_is_python_cans_file(tmp_path_factory, stream) -> None:
    ours, theirs = write_both(tmp_path_factory.mktemp("blf"), stream)
    assert ours == theirs


def test_many_containers_are_python_cans_too(tmp_path: Path) -> None:
    stream = [(k % 2, 1_003_117 + k, k % 3 == 0, k % 11 == 0, k % 97 == 0, 0x123 + k, k % 9,
               bytes(range(k % 200, k % 200 + 8))) for k in range(250)]
    ours, theirs = write_both(tmp_path, stream, repeat=40)  # 10,000 objects, ~4 containers
    assert ours == theirs
    uncompressed = blf.FILE_HEADER_STRUCT.unpack_from(ours)[11]
    assert uncompressed > 3 * CONTAINER  # four log containers, the last one shorter
    with can.BLFReader(str(tmp_path / "ours.blf")) as log:
        assert sum(1 for _ in log) == 10_000


def test_an_empty_log_is_python_cans_empty_file(tmp_path: Path) -> None:
    ours, theirs = write_both(tmp_path, [])
    assert ours == theirs
