"""Test firmware: sample an ADC channel and an SPI encoder, send both on CAN at 250 Hz.

Frame ``0x180 + node_id`` on CAN-A, 8 bytes: ADC code (u16 LE), encoder counts (u16 LE),
status (bit 0: encoder fault), a rolling counter, two spare bytes. The inputs are the board's
named inputs ``adc0`` (volts) and ``angle0`` (degrees): with ``stimulus=plant`` they are bound
to the I/O signals ``<name>.adc0`` and ``<name>.angle0`` that a plant publishes; with
``stimulus=sine`` (the default) they follow a sine of bus time with a phase drawn from the
board's seed. The ISR costs 20,000 cycles plus the SPI transfer.
"""

from __future__ import annotations

import math

from bench.units import NS_PER_S
from firmware_emulators.boards.board import Board
from firmware_emulators.hal.encoder import AbsoluteEncoder, EncoderFault, decode_frame

PERIOD_NS = 4_000_000
ISR_CYCLES = 20_000
TX_MAILBOX = 0


def setup(board: Board) -> None:
    node_id = board.param("node_id", 1)
    can = board.can_module("A")
    can.configure_tx(TX_MAILBOX, 0x180 + node_id)
    phase = board.rng.uniform(0, 2 * math.pi)
    sine = board.param("stimulus", "sine") == "sine"
    if not sine:
        board.inputs.bind("adc0", f"{board.name}.adc0")
        board.inputs.bind("angle0", f"{board.name}.angle0")

    def wave(t: int) -> float:
        return math.sin(2 * math.pi * 0.5 * t / NS_PER_S + phase)

    def angle(t: int) -> float:
        return 40.0 * wave(t) if sine else board.inputs.get("angle0")

    board.adc.connect(0, (lambda t: 1.5 + 1.2 * wave(t)) if sine else "adc0")
    encoder = AbsoluteEncoder(angle, zero_counts=board.param("zero_counts", 0))
    board.spi("A").attach(0, encoder)
    encoder.set_fault(board.param("encoder_fault", "none"))
    counter = [0]

    def isr() -> None:
        code = board.adc.sample(board.node.now)[0]
        frame = int.from_bytes(board.spi("A").transfer(0), "big") >> 6
        try:
            counts, status = decode_frame(frame), 0
        except EncoderFault:
            counts, status = 0, 1
        payload = code.to_bytes(2, "little") + counts.to_bytes(2, "little")
        payload += bytes((status, counter[0] & 0xFF, 0, 0))
        counter[0] += 1
        can.transmit(TX_MAILBOX, payload)

    board.timer("sample", PERIOD_NS, isr, ISR_CYCLES, first_ns=PERIOD_NS)
