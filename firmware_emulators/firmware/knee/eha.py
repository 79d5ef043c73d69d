"""The EHA low-level node (a TMS320F28335): the knee cylinder's position loop at 1 kHz.

Each cycle it reads the stroke reference from ``EhaCommand``, the LVDT (ADC channel 0, 0..3 V
over the 120 mm stroke) and the pressure transducer (channel 1), runs a sliding-mode position
loop and writes the pump motor's speed command, limited to +-3500 rpm; it reports position,
speed, pressure and faults in ``EhaStatus``.

The law: KNEE Eq. 9 is garbled in the text (an adaptive, model-based law with a ``k sat(s /
phi)`` term); this is the faithful stand-in the issue names. With ``e = r - x``, ``s = de/dt +
lambda e``, the speed command is the reference's own speed as feed-forward plus ``k sat(s /
phi)``; ``k``, ``lambda`` and ``phi`` are board parameters (the paper raised k and lowered
lambda for a quick swing, at the price of larger transient errors at motor reversal).

Supervision: no valid command for 20 ms and the node holds the rod where it is (reference =
the position then) and reports ``reference_lost`` until commands come back.
"""

from __future__ import annotations

from typing import Any

from bench.contract.e2e import valid_checksum
from bench.units import NS_PER_S
from firmware_emulators.boards.board import Board
from firmware_emulators.firmware.knee.network import CYCLE_NS, SUPERVISION_CYCLES, message
from firmware_emulators.firmware.sender import Sender, heartbeat
from firmware_emulators.plant.knee import params as P

TX_STATUS, TX_HEARTBEAT, RX_COMMAND = 0, 1, 16
ISR_CYCLES = 18_000  # 120 us at 150 MHz: two conversions, the law, one frame
FAULT = {"none": 0, "stroke_limit": 4, "reference_lost": 5}
# rpm for 1 mm/s of rod speed: the pump's displacement over the piston's area
RPM_PER_MM_S = 60 * P.PISTON_AREA_M2 / (P.PUMP_DISPLACEMENT_M3 * 1000)
# The law's switching gain as rod speed (the 1200 rpm it had on a 3.2 cm^3 pump), so that the
# pump's size does not change the loop
SWITCHING_MM_S = 204.0
SPEED_FILTER_S = 0.005  # the LVDT's derivative, first-order filtered


class SlidingMode:
    def __init__(self, k_rpm: float, lam: float, phi: float) -> None:
        self.k, self.lam, self.phi = k_rpm, lam, phi
        self.x_prev: float | None = None
        self.r_prev: float | None = None
        self.v = 0.0
        self.r_dot = 0.0

    def step(self, dt: float, reference: float, position: float) -> float:
        if self.x_prev is None or self.r_prev is None:
            self.x_prev, self.r_prev = position, reference
        a = dt / (SPEED_FILTER_S + dt)
        self.v += a * ((position - self.x_prev) / dt - self.v)
        self.r_dot += a * ((reference - self.r_prev) / dt - self.r_dot)
        self.x_prev, self.r_prev = position, reference
        e = reference - position
        s = (self.r_dot - self.v) + self.lam * e
        sat = max(-1.0, min(1.0, s / self.phi))
        command = self.r_dot * RPM_PER_MM_S + self.k * sat
        limit = P.MOTOR_SPEED_LIMIT_RPM
        return max(-limit, min(limit, command))


def setup(board: Board) -> None:
    for pin in ("lvdt", "pressure", "motor_rpm"):
        board.inputs.bind(pin, f"{board.name}.{pin}")
    board.adc.connect(0, "lvdt")
    board.adc.connect(1, "pressure")
    board.outputs.bind("speed_cmd", f"{board.name}.speed_cmd")
    command = message("EhaCommand")
    can = board.can_module("A")
    can.configure_rx(RX_COMMAND, command.frame_id)
    status = Sender(board, message("EhaStatus"), TX_STATUS)
    law = SlidingMode(board.param("k_rpm", SWITCHING_MM_S * RPM_PER_MM_S),
                      board.param("lambda", 25.0), board.param("phi", 100.0))
    state: dict[str, Any] = {"reference": None, "enable": False, "stale": 0, "held": None}
    dt = CYCLE_NS / NS_PER_S

    def isr() -> None:
        codes = board.adc.sample(board.node.now)
        position = board.adc.volts(codes[0]) / P.LVDT_V_PER_MM
        pressure = board.adc.volts(codes[1]) / P.ADC_FULL_SCALE_V * P.PRESSURE_FULL_SCALE_BAR
        frame = can.read(RX_COMMAND)
        if frame is not None and valid_checksum(command, frame.data):
            signals = command.decode(frame.data, decode_choices=False)
            state.update(reference=float(signals["StrokeReference"]),
                         enable=bool(signals["Enable"]), stale=0, held=None)
        else:
            state["stale"] += 1
        lost = state["reference"] is not None and state["stale"] >= SUPERVISION_CYCLES
        if lost and state["held"] is None:
            state["held"] = position
        reference = state["held"] if lost else state["reference"]
        speed = 0.0
        if reference is not None and (state["enable"] or lost):
            speed = law.step(dt, reference, position)
        board.cpu.emit(lambda t: board.outputs.write(t, "speed_cmd", speed))
        at_limit = position <= 0.2 or position >= P.STROKE_MM - 0.2
        fault = "reference_lost" if lost else "stroke_limit" if at_limit else "none"
        status.send({"LvdtPosition": max(0.0, min(P.STROKE_MM, position)),
                     "MotorSpeed": round(board.inputs.get("motor_rpm")),
                     "Pressure": min(400.0, pressure), "Fault": FAULT[fault]})

    board.timer("control", CYCLE_NS, isr, ISR_CYCLES, first_ns=CYCLE_NS)
    heartbeat(board, message("Heartbeat_Eha"), mailbox=TX_HEARTBEAT)
