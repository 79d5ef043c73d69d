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
