"""``simserial://`` when things go wrong: one clear SerialException for a bad URL, an unknown
option, no kernel, or a CAN line named as a link; a read that times out returns what came;
a port whose run ended reads nothing and refuses writes, naming why."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
import serial

import bench  # noqa: F401 - registers simserial://
from hil_tests.conftest import KernelFactory


@pytest.mark.parametrize(("url", "needle"), [
    ("simserial://", "expected simserial://LINK[?socket=PATH]"),
    ("simserial://gui?bogus=1", "unknown option bogus"),
])
def test_a_malformed_url_is_one_clear_error(url: str, needle: str) -> None:
    with pytest.raises(serial.SerialException, match=needle.replace("[", r"\[").replace(
            "?", r"\?")):
        serial.serial_for_url(url, timeout=0)


def test_no_kernel_says_where_it_looked(tmp_path: Path) -> None:
    missing = tmp_path / "none.sock"
    with pytest.raises(serial.SerialException, match=f"no hil-bench kernel at {missing}"):
        serial.serial_for_url(f"simserial://gui?socket={missing}", timeout=0)


def test_a_can_line_is_not_a_serial_link(start_kernel: KernelFactory) -> None:
    kernel = start_kernel("palexo.left:1000000", serial=["gui:115200"])
    with pytest.raises(serial.SerialException, match=r"'palexo\.left' is a CAN line"):
        serial.serial_for_url(f"simserial://palexo.left?socket={kernel.socket_path}")
    with pytest.raises(serial.SerialException, match="nope"):
        serial.serial_for_url(f"simserial://nope?socket={kernel.socket_path}")


def test_a_read_times_out_and_an_ended_run_refuses_writes(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(serial=["gui:115200"], until_ns=1_000_000_000, clock="realtime")
    with serial.serial_for_url(f"simserial://gui?socket={kernel.socket_path}",
                               timeout=0.2) as port:
        started = time.monotonic()
        assert port.read(4) == b""  # nothing sent: the timeout, not a hang
        assert 0.15 < time.monotonic() - started < 5
        kernel.wait(30)
        deadline = time.monotonic() + 10
        while port.ended is None and time.monotonic() < deadline:
            port.read(1)
        assert port.ended is not None and port.read(1) == b""
        with pytest.raises(serial.SerialException, match="serial link gui: "):
            port.write(b"late")
