"""The KNEE main controller: a TI F28379D running the fuzzy knee profile at 1 kHz.

Each 1 ms cycle (a CPU-timer ISR) it reads the left and right hip and the knee from three
12-bit absolute encoders on SPI-A (chip selects 0, 1, 2; each calibrated to 0 deg standing,
CCW positive, by its zero count), and the six plantar load cells (left heel, metatarsal, toe,
then right) on ADC channels 0..5. The left (exoskeleton) shoe's summed cell voltage against
the threshold gives the gait phase (``threshold_v`` and ``polarity``: the paper uses 0.1 V and
0.3 V and says both "above is stance" and "below is stance"); the phase picks the rule base;
the fuzzy profile (:mod:`~firmware_emulators.firmware.knee.fuzzy`) filtered by Eq. 7's moving
average over ``k`` samples is the stroke reference sent to the EHA in ``EhaCommand``.

Every 10th cycle it sends ``KneeStatus`` to the host and one telemetry frame
(:mod:`firmware_emulators.firmware.knee.telemetry`) into its software transmit buffer, which each
cycle tops up SCI-A's 16-byte FIFO (at 115200 baud a 1 ms cycle moves 11.5 bytes: a 39-byte frame
leaves in under 4 ms, well inside the 10 ms period). Supervision: no valid ``EhaStatus`` for 20 ms
and ``KneeStatus`` and the telemetry flag the EHA as lost.

Why 1 kHz: the EHA's position loop runs at 1 kHz and needs a fresh reference every cycle; the
profile's own dynamics (a gait cycle of about 1.3 s) would allow 100 Hz, but a 10 ms step in
the reference would be a 10 ms staircase the EHA chases (docs/knee.md).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable

from bench.contract.e2e import valid_checksum
from firmware_emulators.boards.board import Board
from firmware_emulators.firmware.knee import fuzzy
from firmware_emulators.firmware.knee import profile as knee_profile
from firmware_emulators.firmware.knee import telemetry as T
from firmware_emulators.firmware.knee.network import CYCLE_NS, SUPERVISION_CYCLES, message
from firmware_emulators.firmware.sender import Sender, heartbeat
from firmware_emulators.hal.encoder import (
    AbsoluteEncoder,
    EncoderFault,
    counts_to_angle,
    decode_frame,
)

TX_COMMAND, TX_STATUS, TX_HEARTBEAT = 0, 1, 2
RX_EHA, RX_HOST = 16, 17
ENCODERS = ("hip_left", "hip_right", "knee")
CELLS = tuple(f"{side}_{cell}" for side in ("left", "right") for cell in ("heel", "meta", "toe"))
TELEMETRY_EVERY = T.PERIOD_NS // CYCLE_NS
TX_BUFFER = 128  # bytes of software transmit buffer behind the SCI FIFO
MODES = ("idle", "walk", "sit_to_stand", "safe")
ZERO_COUNTS = {"hip_left": 1130, "hip_right": 2987, "knee": 405}  # where each was calibrated
# Declared cycle costs (C28x cycles at 200 MHz)
COST_BASE = 6_000  # entry, mailboxes, host command, supervision
COST_FUZZY = 24_000  # memberships, four rules, Eq. 6 on the 121-point grid, Eq. 7
COST_TELEMETRY = 3_000  # packing, CRC, COBS, once every 10 cycles
COST_SCI_BYTE = 40  # one byte into the FIFO


class KneeMain:
    def __init__(self, board: Board) -> None:
        self.board = board
        self.threshold = board.param("threshold_v", 0.3)
        self.polarity = board.param("polarity", "above")
        if self.polarity not in ("above", "below"):
            from bench.errors import ConfigError

            raise ConfigError(f"polarity {self.polarity!r}: give above or below (which side of "
                              "the threshold is stance)")
        self.average = fuzzy.MovingAverage(board.param("k", 20))
        self.mode = "idle"
        self.cycles = self.eha_stale = 0
        self.eha_seen = False
        self.profile: knee_profile.Profile | None = None
        self.reference = self.stroke = self.plantar = 0.0
        self.angles = dict.fromkeys(ENCODERS, 0.0)
        self.phase = "swing"
        self.eha: dict[str, float] = {}
        self.tx = bytearray()
        self.seq = 0
        self.flags = 0
        spi = board.spi("A")
        for cs, name in enumerate(ENCODERS):
            board.inputs.bind(name, f"{board.name}.{name}")
            spi.attach(cs, AbsoluteEncoder(self._angle_of(name), ZERO_COUNTS[name]))
        board.adc.noise_v = board.param("adc_noise_v", 0.003)
        for channel, cell in enumerate(CELLS):
            board.inputs.bind(cell, f"{board.name}.{cell}")
            board.adc.connect(channel, cell)
        can = board.can_module("A")
        self.rx = {"EhaStatus": (RX_EHA, message("EhaStatus")),
                   "KneeHostCommand": (RX_HOST, message("KneeHostCommand"))}
        for box, spec in self.rx.values():
            can.configure_rx(box, spec.frame_id)
        self.command = Sender(board, message("EhaCommand"), TX_COMMAND)
        self.status = Sender(board, message("KneeStatus"), TX_STATUS)
        heartbeat(board, message("Heartbeat_Main"), mailbox=TX_HEARTBEAT)
        self.sci = board.sci("A")
        self.isr = board.timer("control", CYCLE_NS, self.cycle, self.cost, first_ns=CYCLE_NS)

    def _angle_of(self, name: str) -> Callable[[int], float]:
        return lambda _t: self.board.inputs.get(name)

    def cost(self) -> int:
        telemetry = COST_TELEMETRY if self.cycles % TELEMETRY_EVERY == 0 else 0
        return COST_BASE + COST_FUZZY + telemetry + COST_SCI_BYTE * min(16, len(self.tx))

    def read_encoders(self) -> None:
        spi = self.board.spi("A")
        for cs, name in enumerate(ENCODERS):
            frame = int.from_bytes(spi.transfer(cs), "big") >> 6
            with contextlib.suppress(EncoderFault):  # a bad frame: keep the last good angle
                self.angles[name] = counts_to_angle(decode_frame(frame), ZERO_COUNTS[name])

    def read_mailboxes(self) -> None:
        can = self.board.can_module("A")
        for name, (box, spec) in self.rx.items():
            frame = can.read(box)
            data = frame.data if frame is not None else None
            valid = data is not None and valid_checksum(spec, data)
            if name == "EhaStatus":
                self.eha_stale = 0 if valid else self.eha_stale + 1
                if valid:
                    self.eha_seen = True
                    self.eha = spec.decode(data, decode_choices=False)
            elif valid:
                signals = spec.decode(data, decode_choices=False)
                self.mode = MODES[int(signals["Mode"])]
                k = int(signals["FilterLength"])
                if k != self.average.k:
                    self.average = fuzzy.MovingAverage(k)

    @property
    def eha_lost(self) -> bool:
        return self.eha_seen and self.eha_stale >= SUPERVISION_CYCLES

    def cycle(self) -> None:
        self.cycles += 1
        self.read_encoders()
        codes = self.board.adc.sample(self.board.node.now)
        self.plantar = sum(self.board.adc.volts(c) for c in codes[:3])
        above = self.plantar > self.threshold
        self.phase = "stance" if above == (self.polarity == "above") else "swing"
        self.read_mailboxes()
        self.profile = knee_profile.infer(self.angles["hip_left"], self.angles["hip_right"],
                                         self.phase)
        self.stroke = self.profile.stroke_mm
        self.reference = self.average.update(self.stroke)
        active = self.mode in ("walk", "sit_to_stand")
        self.command.send({"StrokeReference": max(0.0, min(120.0, self.reference)),
                           "Enable": int(active), "Phase": int(self.phase == "stance")})
        if self.isr.overruns:
            self.flags |= T.FLAG_OVERRUN
        if self.cycles % TELEMETRY_EVERY == 0:
            self.report()
        del self.tx[: self.sci.write(bytes(self.tx[:16]))]

    def report(self) -> None:
        knee = max(0.0, self.angles["knee"])
        self.status.send({"HipLeft": self.angles["hip_left"], "HipRight": self.angles["hip_right"],
                          "Phase": int(self.phase == "stance"),
                          "Profile": max(0.0, min(120.0, self.stroke)),
                          "KneeAngle": min(120.0, knee), "EhaLost": int(self.eha_lost)})
        strengths = [f.strength for f in self.profile.firings] if self.profile else []
        f1, f2, f3, f4 = strengths + [0.0] * (4 - len(strengths))
        flags = self.flags | (T.FLAG_EHA_LOST if self.eha_lost else 0)
        frame = T.encode(T.Telemetry(
            T.VERSION, self.seq & 0xFFFF, self.board.node.now // 1_000_000,
            self.angles["hip_left"], self.angles["hip_right"], self.angles["knee"],
            int(self.phase == "stance"), self.plantar, self.stroke, self.reference,
            float(self.eha.get("LvdtPosition", 0.0)), float(self.eha.get("MotorSpeed", 0.0)),
            float(self.eha.get("Pressure", 0.0)), f1, f2, f3, f4, flags))
        self.seq += 1
        if len(self.tx) + len(frame) > TX_BUFFER:
            self.flags = T.FLAG_TX_DROPPED  # told in the next frame that gets through
            return
        self.tx += frame
        self.flags = 0


def setup(board: Board) -> None:
    KneeMain(board)
