"""Signals that interrupt a long-running command: SIGINT (Ctrl-C), SIGTERM and SIGHUP all end it
the same way, as a ``KeyboardInterrupt`` that unwinds to the code which keeps what the run had
written; which signal it was is remembered for the one-line summary."""

from __future__ import annotations

import signal
from types import FrameType

_received: list[str] = []


def _interrupt(signum: int, _frame: FrameType | None) -> None:
    _received.append(signal.Signals(signum).name)
    if len(_received) == 1:  # once: a second signal must not cut short the cleanup it started
        raise KeyboardInterrupt


def raise_on_termination() -> None:
    """SIGINT, SIGTERM and SIGHUP raise ``KeyboardInterrupt`` in the main thread (the first
    of them; later ones are only remembered)."""
    _received.clear()
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, _interrupt)


def interrupting_signal() -> str:
    """The name of the signal that interrupted the command (SIGINT if none was recorded)."""
    return _received[-1] if _received else "SIGINT"


def stop_requests() -> list[str]:
    """For a command that runs until stopped: SIGINT, SIGTERM and SIGHUP append their name to
    the list returned (true once one came), so the command's loop ends and it cleans up."""
    received: list[str] = []

    def note(signum: int, _frame: FrameType | None) -> None:
        received.append(signal.Signals(signum).name)

    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, note)
    return received
