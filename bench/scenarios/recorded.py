"""A scenario's run with its recording: the session opened before the network starts (so that
it records live), handed to the run, and closed if the run fails (so that a failed run never
leaves a viewer or a file half open); on success what only the end knows (the truth, the
verdict) is written and the session closed (:func:`finished`)."""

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


def finished(session: RecordingSession | None,
             write_end: Callable[[RecordingSession], None]) -> None:
    """Write the run's end into its recording (if it has one), and close it even if that
    fails."""
    if session is None:
        return
    try:
        write_end(session)
    finally:
        session.close()
