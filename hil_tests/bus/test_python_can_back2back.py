"""simcan under python-can's own back-to-back suite (hil_tests/bus/python_can_suite/, python-can's
``test/back2back_test.py`` as released): two buses on one line of a realtime kernel, each case
sending on one and receiving on the other, so that a python-can tool that works on ``virtual``
or ``socketcan`` works on a bench line.

The cases run as python-can wrote them, setUp included (the buses find the kernel through
``HIL_BENCH_SOCKET``). Three of them python-can skips; two run here: ``test_timestamp`` (skipped
on CI servers for their timing; a realtime kernel keeps it) and ``test_message_is_rx``
(skipped as undecided). Where simcan differs, by design, the case is replaced by a test of
what it does instead:

- CAN FD (``test_fd_message``, ``test_fd_message_with_brs``): refused with one clear error,
  nothing reaches the line (the bench's controllers, eCAN and DCAN, are classic CAN);
- ``test_message_is_rx_receive_own_messages``: a bus's own frame comes back ``is_rx=False``,
  as SocketCAN marks it (python-can's skipped case asks for True).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import can
import pytest

from bench.bus.paths import SOCKET_ENV
from bench.bus.server.launcher import KernelProcess
from hil_tests.bus.python_can_suite import back2back_test as upstream
from hil_tests.conftest import KernelFactory

LINE = "b2b"


def _unskipped(case: Any) -> Any:
    """python-can's case without its ``unittest.skip`` decorator (which wraps it, when its
    condition holds)."""
    return getattr(case, "__wrapped__", case)


class _OnARealtimeKernel:
    """Each case on a kernel of its own, with one line at python-can's bit rate."""

    INTERFACE_1 = INTERFACE_2 = "simcan"
    CHANNEL_1 = CHANNEL_2 = LINE

    @pytest.fixture(autouse=True)
    def _kernel(self, start_kernel: KernelFactory,
                monkeypatch: pytest.MonkeyPatch) -> Iterator[KernelProcess]:
        kernel = start_kernel(f"{LINE}:{upstream.Back2BackTestCase.BITRATE}",
                              clock="realtime")
        monkeypatch.setenv(SOCKET_ENV, str(kernel.socket_path))
        yield kernel


class TestSimcanBack2Back(_OnARealtimeKernel, upstream.Back2BackTestCase):
    test_timestamp = _unskipped(upstream.Back2BackTestCase.test_timestamp)
    test_message_is_rx = _unskipped(upstream.Back2BackTestCase.test_message_is_rx)

    def test_message_is_rx_receive_own_messages(self) -> None:
        with can.Bus(channel=LINE, interface="simcan", receive_own_messages=True) as bus3:
            bus3.send(can.Message(arbitration_id=0x300, is_extended_id=False, data=[2, 1, 3]))
            own = bus3.recv(self.TIMEOUT)
            assert own is not None and own.arbitration_id == 0x300 and not own.is_rx
            received = self.bus1.recv(self.TIMEOUT)
            assert received is not None and received.is_rx

    def _refused(self, msg: can.Message) -> None:
        with pytest.raises(ValueError, match="classic CAN"):
            self.bus1.send(msg)
        assert self.bus2.recv(self.TIMEOUT) is None

    def test_fd_message(self) -> None:
        self._refused(can.Message(is_fd=True, is_extended_id=True, arbitration_id=0x56789,
                                  data=[0xFF] * 64))

    def test_fd_message_with_brs(self) -> None:
        self._refused(can.Message(is_fd=True, bitrate_switch=True, is_extended_id=True,
                                  arbitration_id=0x98765, data=[0xFF] * 48))


class TestSimcanThreadSafeBus(_OnARealtimeKernel, upstream.TestThreadSafeBus):
    """python-can's thread-safety cases (100 senders, 100 receivers) on ThreadSafeBus."""

    test_timestamp = _unskipped(upstream.Back2BackTestCase.test_timestamp)
    test_message_is_rx = _unskipped(upstream.Back2BackTestCase.test_message_is_rx)
    test_message_is_rx_receive_own_messages = \
        TestSimcanBack2Back.test_message_is_rx_receive_own_messages
    _refused = TestSimcanBack2Back._refused
    test_fd_message = TestSimcanBack2Back.test_fd_message
    test_fd_message_with_brs = TestSimcanBack2Back.test_fd_message_with_brs
