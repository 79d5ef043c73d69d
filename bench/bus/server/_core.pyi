from collections.abc import Callable
from typing import Any

WINDOWS_NS: tuple[tuple[str, int], ...]
BUCKET_NS: int

class Frame:
    can_id: int
    flags: int
    dlc: int
    data: bytes
    extended: bool
    remote: bool
    release: int
    sender: Any
    sender_name: str
    seq: int
    key: int
    bits: int
    start: int
    end: int
    port: Any
    error: int | None
    def __init__(self, can_id: int, flags: int, dlc: int, data: bytes, extended: bool,
                 remote: bool, release: int, sender: Any, sender_name: str, seq: int) -> None: ...

class Line:
    name: str
    bitrate: int
    index: int
    intermission_ns: int
    idle_at: int
    accepted: int
    frames: int
    error_frames: int
    bits: int
    occupied_ns: int
    per_sender: dict[str, int]
    max_queue_delay_ns: dict[int, int]
    max_response_ns: dict[int, int]
    @property
    def pending(self) -> int: ...
    @property
    def current(self) -> Frame | None: ...
    def __init__(self, name: str, bitrate: int, index: int) -> None: ...
    def submit(self, frame: Frame) -> None: ...
    def next_event(self) -> int | None: ...
    def complete(self, now: int) -> Frame | None: ...
    def arbitrate(self, now: int) -> Frame | None: ...
    def retry(self, frame: Frame, at: int) -> None: ...
    def take_back(self, sender: Any, can_id: int, extended: bool) -> list[Frame]: ...
    def submit_late(self, frames: list[Frame], now: int, arrived: int) -> Frame | None: ...
    def bits_to_ns(self, bits: int) -> int: ...
    def occupied_until(self, elapsed_ns: int) -> int: ...
    def peak_window_load(self, window_ns: int, elapsed_ns: int) -> float: ...

class Delivery:
    def __init__(self, lines: list[Any], faults: Any, wake_earlier: Callable[[Any, int], None],
                 undelivered: set[Any], backlog: set[Any],
                 log_write: Callable[[Any, int, Frame | None], None] | None,
                 delivered: Callable[[int], None] | None, *, own_flag: int, max_records: int,
                 error_ack: int, error_bit: int) -> None: ...
    def set_peers(self, line: int, attached: list[tuple[Any, Any]],
                  receivers: list[tuple[Any, Any]]) -> None: ...
    def complete_all(self, t: int) -> bool: ...
    def arbitrate_all(self, t: int) -> None: ...
    def started(self, line: Line, frame: Frame) -> None: ...
    def run_quiet(self, now: int, horizon: int, budget: int) -> tuple[int, int, bool]: ...
