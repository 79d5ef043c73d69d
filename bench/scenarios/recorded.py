"""A scenario's run with its recording: the session opened before the network starts (so that
it records live), handed to the run, and closed if the run fails (so that a failed run never
leaves a viewer or a file half open); on success the caller adds the verdict and closes it."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, TypeVar

if TYPE_CHECKING:
    from bench.record.session import RecordingSession

R = TypeVar("R")


def recorded(open_session: Callable[[], RecordingSession | None],
             run: Callable[[RecordingSession | None], R]) -> tuple[R, RecordingSession | None]:
    session = open_session()
    try:
        return run(session), session
    except BaseException:
        if session is not None:
            session.close()
        raise
