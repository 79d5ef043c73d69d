"""Faults injected inside a board: its firmware runs unchanged, and the board's hardware (or
its frames' protection) misbehaves from the fault's bus time to its end.

* ``silent``: every transmit request goes nowhere (counted as ``suppressed`` in the board's
  report), as when firmware stops writing its mailboxes; the process lives and receives.
* ``delay``: every frame leaves its ISR ``us`` microseconds late, as an ISR that overruns.
* ``bad-crc``, ``bad-counter``, ``stale``: the protected frames the board sends carry an
  inverted checksum, an alive counter that advances by ``step`` (0: frozen; it stays moved
  afterwards, as a node's counter would), or the values of the fault's start with a live
  counter and a valid checksum.
* ``encoder``: its SPI encoders stick or report a parity, magnet or CORDIC fault.
* ``adc``: one ADC input is open (reads the reference), shorted (0 V), stuck at its last
  conversion, or drifts by ``rate`` V/s (on a C board, ``channel`` is 16 x module + input:
  A0 = 0, B3 = 19).

They happen at exact bus times, so a virtual run with a fault is as deterministic as one
without. The first five are the board model's (``c_board/src/model_e2e.c``): they act on the
frames as the board hands them to its CAN module, for Python and C firmware alike; the
encoder and ADC faults are the Python HAL's on a Python board, the model's on a C board. The
kernel injects the rest (:mod:`bench.bus.server.injection`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from bench.bus.fault_spec import FaultSpec
from bench.bus.fault_targets import FaultTargets, check_fault
from bench.errors import ConfigError
from firmware_emulators.boards.board import Board
from firmware_emulators.hal.adc import FAULT_MODES as ADC_FAULT_MODES
from firmware_emulators.hal.encoder import FAULTS, AbsoluteEncoder


def schedule_faults(board: Board, faults: Iterable[FaultSpec]) -> None:
    targets = FaultTargets(f"board {board.name}", [board.name],
                           on_can=[board.name] if board.can else [], layer="board")
    for fault in faults:
        check_fault(fault, targets)
        if fault.kind in MODEL_KINDS:
            _in_model(board, fault)
            continue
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


def model_param(fault: FaultSpec) -> int:
    """What the board model takes with a fault of its kinds: the delay in ns, the step, an
    encoder's chip select and mode ((cs + 1) * 16 + mode; cs -1: every encoder), a C board's
    ADC input fault (the drift in uV/s from bit 16 up, the mode in bits 8-15, the input
    16 x module + channel in bits 0-7: model_e2e.c decodes it)."""
    if fault.kind == "adc":
        mode = ADC_FAULT_MODES.index(str(fault.params["mode"]))
        uv_per_s = round(float(fault.params["rate"]) * 1e6)  # (the language's rate is >= 0)
        return uv_per_s << 16 | mode << 8 | int(fault.params["channel"])
    if fault.kind == "delay":
        return round(float(fault.params["us"]) * 1000)
    if fault.kind == "encoder":
        return (int(fault.params["cs"]) + 1) * 16 + FAULTS.index(str(fault.params["mode"]))
    return int(fault.params["step"]) if fault.kind == "bad-counter" else 0


def _in_model(board: Board, fault: FaultSpec) -> None:
    """silent, delay, bad-crc, bad-counter, stale: the board model's (model_e2e.c), at the
    fault's bus times (before anything else the board does at them)."""
    param = model_param(fault)
    model = board.cpu.model
    model.fault_at(fault.start_ns, fault.kind, True, param)
    if fault.end_ns is not None:
        model.fault_at(fault.end_ns, fault.kind, False, param)
    board.cpu.arm()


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
ACTIONS: dict[str, Callable[[Board, FaultSpec], Actions]] = {"encoder": _encoder, "adc": _adc}
# ...and those the board model injects itself, for Python and C firmware alike
MODEL_KINDS = ("silent", "delay", "bad-crc", "bad-counter", "stale")
