"""The host controller against a test EHA board on simcan, in virtual time."""

from __future__ import annotations

from pathlib import Path

import can
import cantools
import numpy as np
import pytest

from bench.bus.client.participant import Participant
from bench.contract.e2e import protect
from bench.errors import BenchTimeoutError, ConfigError
from bench.host.checker import FrameChecker
from bench.host.controller import BusHost, HostCore, TimedHost
from firmware_emulators.boards import F28379D, Board
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import ParticipantThread

DB = cantools.database.load_file(
    Path(__file__).resolve().parents[2] / "dbc" / "knee_exo.dbc", strict=True)
COMMAND, STATUS = DB.get_message_by_name("EhaCommand"), DB.get_message_by_name("EhaStatus")
MALFORMED_TRIGGER = 77.0  # a stroke reference that makes the test EHA send garbage


def ideal_eha(node: Participant) -> None:
    """An EHA whose cylinder is wherever it is told to be, reporting every 1 ms."""
    board = Board(F28379D, node, {"A": "knee"})
    can_a = board.can_module("A")
    can_a.configure_rx(0, COMMAND.frame_id)
    can_a.configure_tx(1, STATUS.frame_id)
    state = {"stroke": 0.0, "counter": 0}

    def isr() -> None:
        frame = can_a.read(0)
        if frame is not None:
            state["stroke"] = COMMAND.decode(frame.data)["StrokeReference"]
        payload = protect(STATUS, {"LvdtPosition": state["stroke"], "MotorSpeed": 0,
                                   "Pressure": 0, "Fault": 0}, state["counter"])
        state["counter"] += 1
        if state["stroke"] == MALFORMED_TRIGGER:
            payload = payload[:7] + bytes([payload[7] ^ 0x5A]) if state["counter"] % 2 else (
                payload[:4])
        can_a.transmit(1, payload)

    board.timer("eha", 1_000_000, isr, 20_000, first_ns=500_000)


@pytest.fixture
def host_and_eha(start_kernel: KernelFactory, tmp_path: Path):  # type: ignore[no-untyped-def]
    kernel = start_kernel("knee:1000000", participants=2, until_ns=2_000_000_000,
                          log_path=tmp_path / "knee.log")
    eha = ParticipantThread("eha", kernel.socket_path, ideal_eha)
    node = Participant("main", kernel.socket_path)
    host = TimedHost(HostCore(DB, "Main"), node, "knee")
    yield host
    node.close()
    eha.join(60)
    kernel.wait(60)


def test_send_and_expect_round_trip_with_bus_timestamps(host_and_eha: TimedHost) -> None:
    host = host_and_eha
    host.update("EhaCommand", {"StrokeReference": 42.5, "Enable": 1})
    status = host.expect("EhaStatus", where={"LvdtPosition": 42.5}, within=0.05)
    assert status["LvdtPosition"] == pytest.approx(42.5)
    assert 0.0005 < status.timestamp <= 0.003  # the EHA's next 1 ms tick after the command
    assert host.expect("EhaStatus", where={"LvdtPosition": 42.504}).name == "EhaStatus"
    history = host.core.arrays("EhaStatus")
    assert np.all(np.diff(history["timestamp"]) > 0) and history["LvdtPosition"][-1] == 42.5


def test_cyclic_frames_carry_counters_and_checksums(host_and_eha: TimedHost) -> None:
    host = host_and_eha
    checker = FrameChecker(DB, period_tolerance=0.05)
    with can.Bus(interface="simcan", channel="knee", socket=str(host.node.link.path)) as bus:
        notifier = can.Notifier(bus, [checker])  # bus time has not started yet: sees it all
        try:
            host.update("EhaCommand", {"StrokeReference": 30.0, "Enable": 1})
            host.expect("EhaStatus", where={"LvdtPosition": 30.0}, within=0.05)
            with pytest.raises(BenchTimeoutError):  # let 0.1 s of traffic pass
                host.expect("EhaStatus", where={"LvdtPosition": 31.0}, within=0.1)
        finally:
            notifier.stop()
    assert checker.report.frames > 150 and checker.report.passed, checker.report.examples[:3]


def test_expect_times_out_with_a_clear_message(host_and_eha: TimedHost) -> None:
    host = host_and_eha
    host.update("EhaCommand", {"StrokeReference": 10.0})
    with pytest.raises(BenchTimeoutError, match=r"EhaStatus with LvdtPosition == 10\.02: "
                                                r"not seen within 0\.02 s of bus time"):
        host.expect("EhaStatus", where={"LvdtPosition": 10.02}, within=0.02)
    with pytest.raises(ConfigError, match="no message 'Nope'"):
        host.expect("Nope")


def test_malformed_frames_are_counted_and_reception_goes_on(host_and_eha: TimedHost) -> None:
    host = host_and_eha
    host.update("EhaCommand", {"StrokeReference": MALFORMED_TRIGGER})
    with pytest.raises(BenchTimeoutError):
        host.expect("EhaStatus", where={"LvdtPosition": MALFORMED_TRIGGER}, within=0.02)
    bad = host.core.malformed["EhaStatus"]
    assert len(bad) >= 18 and {reason.split(",")[0] for _, _, reason in bad} >= {
        "checksum does not match", "DLC 4"}
    host.update("EhaCommand", {"StrokeReference": 12.0})
    assert host.expect("EhaStatus", where={"LvdtPosition": 12.0}, within=0.01)


def test_the_host_never_matches_its_own_frames(start_kernel: KernelFactory) -> None:
    kernel = start_kernel("knee:1000000")
    sock = str(kernel.socket_path)
    # A second node on the line acknowledges the host's frames (a lone node gets no ACK).
    with can.Bus(interface="simcan", channel="knee", socket=sock) as _listener, can.Bus(
        interface="simcan", channel="knee", socket=sock, receive_own_messages=True
    ) as bus:
        host = BusHost(HostCore(DB, "Main"), bus)
        try:
            host.send("EhaCommand", {"StrokeReference": 5.0, "Enable": 1})
            with pytest.raises(BenchTimeoutError, match="EhaCommand"):
                host.expect("EhaCommand", within=0.3)
        finally:
            host.stop()
