"""The shapes of the JSON reports the bench's child processes write at the end of a run: the
kernel's statistics (``--stats``) and a board's report. Written by the kernel and the boards,
read by the runner, the timing report and the summary table: the keys are named once here, and
the type checker holds both sides to them (at run time they are plain dicts and JSON).
"""

from __future__ import annotations

from typing import Any, NotRequired, TypedDict


class LagSummary(TypedDict):
    """Microseconds from a frame's end on the bus to its delivery (realtime), or a timed
    participant's steps from its wake to its yield (``frames`` counts them)."""

    frames: float
    p50: float
    p99: float
    max: float
    quantiles: NotRequired[list[float]]  # at each of bench.bus.lag.QUANTILES: the distribution


class StepSummary(TypedDict):
    steps: float
    p50: float
    p99: float
    max: float
    overruns: int  # wakes it was still busy for, or asked for after they had passed
    skipped_periods: int  # periods of its periodic timers that ran once for several, late


class TrafficStats(TypedDict):
    """What a line carried (the kernel's lines, ``server/line.py``)."""

    frames: int
    error_frames: int
    bits: int
    load: float
    peak_load: dict[str, float]  # window name ("10ms", ...) -> load in it
    per_sender: dict[str, int]
    max_queue_delay_us: dict[str, float]  # "0x1A0" -> us
    max_response_us: dict[str, float]


class _LineReportBase(TrafficStats):
    bitrate: int
    pending: int


class LineReport(_LineReportBase, total=False):
    """One CAN line in the kernel's report: the kernel's lines have the first two keys, a line
    on a python-can bus (``--bus``, heard by the runner) the last two."""

    accepted: int
    queued_at_end: int
    timing: str  # whose clock stamped its frames
    bus: str  # the python-can bus it was heard on


class SerialStats(TypedDict, total=False):
    baud: int
    bytes: int
    lost: int  # only when a fault dropped bytes


class Departure(TypedDict):
    name: str
    pid: int
    bus_time_s: float
    reason: str


class SignalStats(TypedDict):
    names: list[str]
    updates: int


class _KernelStatsBase(TypedDict):
    clock: str
    bus_time_s: float
    wall_time_s: float
    realtime_factor: float
    kernel_cpu_s: float
    # instants at which the kernel woke somebody: in virtual time each a round trip it waited
    # for, what bounds a network's speed (docs/performance.md)
    wake_instants: int
    lines: dict[str, LineReport]
    signals: SignalStats
    serial: dict[str, SerialStats]
    departures: list[Departure]
    # each fault's events: {"fault": spec, "bus_time_s", "event", and what the kind adds}
    faults: list[dict[str, Any]]
    ended: str | None  # why the run ended (None: it was still running)


class KernelStats(_KernelStatsBase, total=False):
    """The kernel's whole report: the three lag keys only in real time; the last three are the
    system runner's, added to the kernel's (scheduling and fault_plan when a run had them)."""

    delivery_lag_us: LagSummary  # where the kernel hands frames on
    participant_steps_us: dict[str, StepSummary]
    receiver_lag_us: dict[str, dict[str, LagSummary]]  # where each timed participant reads
    scheduling: dict[str, Any]  # the real-time scheduling each process got
    cpus: list[int]  # the system runner's: the CPUs the run's processes could run on
    fault_plan: list[str]  # the run's faults as specs


class IsrStats(TypedDict):
    runs: int
    overruns: int
    lost: int
    worst_us: float


class CpuStats(TypedDict):
    load: float  # 0..1 of the board's CPU time spent in ISRs
    isrs: dict[str, IsrStats]


class CanCounters(TypedDict, total=False):
    state: str  # "error-active", "error-passive", "bus-off"
    tec: int
    rec: int
    rx_overruns: int
    rx_dropped: int
    transmitted: int
    received: int
    suppressed: int  # the last three only when not 0
    busy: int
    aborted: int


class BackgroundStats(TypedDict):
    """A C board's main() (docs/c-firmware.md: the background loop's turn)."""

    turns: int
    blocks: int  # basic blocks of its code it ran, in all its turns
    state: str  # at the end: "polling", "waiting" (for bus time), "idle" (for ever), "ended"


class BoardReport(TypedDict):
    """What a board's process writes at its end (a crashed board writes nothing)."""

    board: str  # the part, e.g. TMS320F28335
    cpu: CpuStats
    can: dict[str, CanCounters]  # module letter -> its controller
    sci: dict[str, dict[str, int]]
    adc_conversions: int
    background: NotRequired[BackgroundStats]  # C boards only
    wakes: NotRequired[int]  # C boards: the kernel's wakes it took (virtual time: round trips)
    events_ahead: NotRequired[int]  # C boards: its events run in a wake before their own
    # (the kernel's horizon: bench/bus/server/lookahead.py)
    # a C board's Example_PassCount and Example_Fail, TI's examples' watch variables (when
    # either is not 0)
    example: NotRequired[dict[str, int]]
