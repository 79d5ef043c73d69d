"""Faults injected inside a board: its firmware runs unchanged, and the board's hardware (or
its frames' protection) misbehaves from the fault's bus time to its end.

* ``silent``: every transmit request goes nowhere (counted as ``suppressed`` in the board's
  report), as when firmware stops writing its mailboxes; the process lives and receives.
* ``delay``: every frame leaves its ISR ``us`` microseconds late, as an ISR that overruns.
* ``bad-crc``, ``bad-counter``, ``stale``: the protected frames (``Sender``) carry an inverted
  checksum, an alive counter that advances by ``step`` (0: frozen), or the values of the
  fault's start with a valid counter and checksum.
* ``encoder``: its SPI encoders stick or report a parity, magnet or CORDIC fault.
* ``adc``: one ADC input is open (reads the reference), shorted (0 V), stuck at its last
  conversion, or drifts by ``rate`` V/s.

They are scheduled on the board's own timers, so they happen at exact bus times and a virtual
run with a fault is as deterministic as one without. The kernel injects the rest
(:mod:`bench.bus.server.injection`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from bench.bus.fault_spec import FaultSpec
from bench.bus.fault_targets import FaultTargets, check_fault
from bench.errors import ConfigError
from firmware_emulators.boards.board import Board
from firmware_emulators.hal.encoder import AbsoluteEncoder


def schedule_faults(board: Board, faults: Iterable[FaultSpec]) -> None:
    targets = FaultTargets(f"board {board.name}", [board.name],
                           on_can=[board.name] if board.can else [], layer="board")
    for fault in faults:
        check_fault(fault, targets)
        on, off = _actions(board, fault)
        board.node.call_at(fault.start_ns, on)
        if fault.end_ns is not None:
            board.node.call_at(fault.end_ns, off)


Actions = tuple[Callable[[], None], Callable[[], None]]  # at the fault's start, at its end


def _actions(board: Board, fault: FaultSpec) -> Actions:
    make = ACTIONS.get(fault.kind)
    if make is None:
        raise ConfigError(f"--fault {fault.text}: no board injects {fault.kind} faults")
    return make(board, fault)


def _set_all(board: Board, attribute: str, value: object) -> Callable[[], None]:
    """Set ``attribute`` of each of the board's CAN controllers."""
    def apply() -> None:
        for controller in board.can.values():
            setattr(controller, attribute, value)
    return apply


def _silent(board: Board, fault: FaultSpec) -> Actions:
    return _set_all(board, "silenced", True), _set_all(board, "silenced", False)


def _delay(board: Board, fault: FaultSpec) -> Actions:
    return (_set_all(board, "delay_ns", round(float(fault.params["us"]) * 1000)),
            _set_all(board, "delay_ns", 0))


def _protection(board: Board, fault: FaultSpec) -> Actions:
    """bad-crc, bad-counter, stale: what the board's Sender does to its protected frames."""
    def start() -> None:
        board.e2e_faults[fault.kind] = fault.params

    def end() -> None:
        board.e2e_faults.pop(fault.kind, None)

    return start, end


def _encoder(board: Board, fault: FaultSpec) -> Actions:
    """The board's SPI encoders (found when the fault starts: firmware attaches them)."""
    cs = int(fault.params["cs"])

    def encoders() -> list[AbsoluteEncoder]:
        found = [device for spi in board.spi_masters() for select, device in
                 sorted(spi.devices.items()) if isinstance(device, AbsoluteEncoder)
                 and cs in (-1, select)]
        if not found:
            raise ConfigError(f"--fault {fault.text}: {board.name} has no SPI encoder"
                              + (f" on chip select {cs}" if cs >= 0 else ""))
        return found

    def on() -> None:
        for encoder in encoders():
            encoder.set_fault(str(fault.params["mode"]))

    def off() -> None:
        for encoder in encoders():
            encoder.set_fault("none")

    return on, off


def _adc(board: Board, fault: FaultSpec) -> Actions:
    channel = int(fault.params["channel"])
    if not 0 <= channel < board.adc.channels:
        raise ConfigError(f"--fault {fault.text}: {board.spec.part} has ADC channels "
                          f"0..{board.adc.channels - 1}")
    return (lambda: board.adc.set_fault(channel, str(fault.params["mode"]),
                                        float(fault.params["rate"])),
            lambda: board.adc.set_fault(channel, None))


# Each kind a board injects (fault_spec.KINDS, layer "board"): what starts and ends it
ACTIONS: dict[str, Callable[[Board, FaultSpec], Actions]] = {
    "silent": _silent, "delay": _delay, "bad-crc": _protection, "bad-counter": _protection,
    "stale": _protection, "encoder": _encoder, "adc": _adc,
}
