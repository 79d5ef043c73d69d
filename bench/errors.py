"""The bench's one exception tree.

Every error the bench raises on purpose derives from :class:`BenchError`, and where a stdlib
type describes the same failure the subclass inherits it too, so callers can catch either
(the pattern of python-can's ``can/exceptions.py``). Errors met on a CAN bus also inherit the
matching python-can exception, so python-can tools treat them as their own.
"""

from __future__ import annotations

import can


class BenchError(Exception):
    """Root of every error the bench raises on purpose."""


class BenchTimeoutError(BenchError, TimeoutError):
    """Something awaited in bus time or wall time did not happen in time."""


class ConfigError(BenchError, ValueError):
    """A user-supplied setting (line spec, clock name, bitrate, ...) is invalid."""


class FirmwareBuildError(BenchError):
    """C firmware that does not build: the compiler's output says where."""


class PastTimeError(BenchError, ValueError):
    """A participant asked for something at a bus time that has already passed."""


class FrameFormatError(BenchError, ValueError):
    """A frame the classic-CAN wire model cannot carry (CAN FD, DLC above 8, bad ID)."""


class UnknownLineError(BenchError, LookupError, can.CanInitializationError):
    """A CAN line name the running kernel does not own (a ``simcan`` bus cannot open)."""


class KernelUnreachableError(BenchError, ConnectionError, can.CanInitializationError):
    """No kernel answers at the socket path a client looked at (a ``simcan`` bus cannot open)."""


class ProtocolError(BenchError):
    """Malformed or out-of-order data on a kernel socket."""


class KernelStopped(BenchError):
    """The kernel ended the run (its end time was reached, or it was shut down)."""


class TxQueueFullError(BenchError, can.CanOperationError):
    """A transmit queue stayed full for the whole send timeout (back-pressure, not loss)."""


class LookaheadError(BenchError):
    """A participant that computed ahead on held inputs saw them change inside that window."""


class RunInterrupted(BenchError):
    """A run stopped by a signal before its end time; what it wrote so far is kept."""

    def __init__(self, signal_name: str, bus_s: float, log_path: object | None,
                 lines: tuple[str, ...] = ()) -> None:
        super().__init__(f"interrupted by {signal_name} at {bus_s:g} s of bus time")
        self.signal_name, self.bus_s, self.log_path = signal_name, bus_s, log_path
        self.lines = lines  # the run's CAN lines, in the log's channel order


class BoardFailed(BenchError):
    """A board's process ended badly (a C firmware's crash, hang or stop, a Python board's
    exception) while the run went on to its end: the message names it, and the run's log, kept
    to the end, goes with it so that the command can keep it for the user."""

    def __init__(self, message: str, log_path: object | None,
                 lines: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.log_path, self.lines = log_path, lines  # the lines in the log's channel order
