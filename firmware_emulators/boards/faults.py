"""Faults injected inside a board (``silent``, ``delay``): its firmware runs unchanged, and
the board's CAN controllers misbehave from the fault's bus time to its end.

* ``silent``: every transmit request goes nowhere (counted as ``suppressed`` in the board's
  report), as when firmware stops writing its mailboxes; the process lives and receives.
* ``delay``: every frame leaves its ISR ``us`` microseconds late, as an ISR that overruns.

They are scheduled on the board's own timers, so they happen at exact bus times and a virtual
run with a fault is as deterministic as one without. The kernel injects the rest
(:mod:`bench.bus.injection`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from bench.bus.fault_spec import FaultSpec
from bench.errors import ConfigError
from firmware_emulators.boards.board import Board


def schedule_faults(board: Board, faults: Iterable[FaultSpec]) -> None:
    for fault in faults:
        if fault.layer != "board":
            raise ConfigError(f"--fault {fault.text}: a {fault.kind} fault is the kernel's "
                              "to inject (give it to hil-bench bus, run or up)")
        if fault.target != board.name:
            raise ConfigError(f"--fault {fault.text}: it targets {fault.target}, and this "
                              f"board is {board.name}")
        on, off = _actions(board, fault)
        board.node.call_at(fault.start_ns, on)
        if fault.end_ns is not None:
            board.node.call_at(fault.end_ns, off)


def _actions(board: Board, fault: FaultSpec) -> tuple[Callable[[], None], Callable[[], None]]:
    controllers = list(board.can.values())

    def set_all(attribute: str, value: object) -> Callable[[], None]:
        def apply() -> None:
            for controller in controllers:
                setattr(controller, attribute, value)
        return apply

    if fault.kind == "silent":
        return set_all("silenced", True), set_all("silenced", False)
    if fault.kind == "delay":
        return set_all("delay_ns", round(fault.params["us"] * 1000)), set_all("delay_ns", 0)
    raise ConfigError(f"--fault {fault.text}: no board injects {fault.kind} faults")
