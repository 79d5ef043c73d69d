"""The HAL's peripheral models on their own: ADC, encoder, CAN mailboxes, error counters."""

from __future__ import annotations

import statistics
from dataclasses import dataclass, field

import pytest

from bench.bus import protocol as p
from firmware_emulators.hal import (
    AbsoluteEncoder,
    Adc,
    CanController,
    EncoderFault,
    ErrorCounters,
    ErrorState,
    Inputs,
    decode_frame,
)
from firmware_emulators.hal.cpu import Cpu
from firmware_emulators.hal.encoder import angle_to_counts, counts_to_angle, encode_frame
from firmware_emulators.hal.noise import BoardRandom


def adc(noise_v: float = 0.0, seed: int = 1) -> Adc:
    return Adc("TMS320F28335", 16, Inputs(), BoardRandom(f"{seed}"), noise_v=noise_v)


@pytest.mark.parametrize(
    ("volts", "code"),
    [(0.0, 0), (3.0, 4095), (1.5, 2048), (3.0 / 4095, 1), (-0.4, 0), (3.3, 4095),
     (2.9998, 4095), (2.9996, 4094)],
)
def test_adc_quantizes_and_clips_at_the_rails(volts: float, code: int) -> None:
    assert adc().code(volts) == code


def test_adc_noise_has_the_configured_spread_and_repeats_with_its_seed() -> None:
    noisy = adc(noise_v=0.01, seed=7)
    codes = [noisy.code(1.5) for _ in range(20_000)]
    assert statistics.fmean(codes) == pytest.approx(2047.5, abs=0.5)
    assert statistics.pstdev(codes) == pytest.approx(0.01 / 3.0 * 4095, rel=0.05)
    again = adc(noise_v=0.01, seed=7)
    assert [again.code(1.5) for _ in range(20_000)] == codes


def test_adc_samples_its_sources_on_a_trigger() -> None:
    converter = adc()
    converter.inputs.set("sem", 2.25)
    converter.connect(3, "sem")
    converter.connect(5, lambda t: t / 1e9)  # one volt per second of bus time
    assert converter.sample(1_500_000_000)[3:6] == [3071, 0, 2048]
    with pytest.raises(ValueError, match=r"channels 0\.\.15; there is no channel 16"):
        converter.connect(16, "x")


def test_encoder_counts_round_trip_over_the_whole_circle() -> None:
    for counts in range(4096):
        frame = encode_frame(counts)
        assert decode_frame(frame) == counts
        assert angle_to_counts(counts_to_angle(counts)) == counts


def test_encoder_wraps_and_is_calibrated_to_zero_at_standing() -> None:
    assert angle_to_counts(359.98) == 0 and angle_to_counts(-0.04) == 0
    assert angle_to_counts(359.95) == 4095  # one count is 0.088 deg
    assert angle_to_counts(-360 / 4096) == 4095
    standing = 1234  # what the encoder reads with the leg straight
    encoder = AbsoluteEncoder(lambda t: 10.0 if t else 0.0, zero_counts=standing)
    assert decode_frame(encoder.frame(0)) == standing
    angle = counts_to_angle(decode_frame(encoder.frame(1)), standing)
    assert angle == pytest.approx(10.0, abs=0.09)  # within one count


@pytest.mark.parametrize(("fault", "needle"), [("parity", "parity"), ("magnet", "magnetic"),
                                               ("cordic", "CORDIC")])
def test_encoder_fault_frames_are_detected(fault: str, needle: str) -> None:
    encoder = AbsoluteEncoder(lambda t: 45.0)
    encoder.set_fault(fault)
    with pytest.raises(EncoderFault, match=needle):
        decode_frame(int.from_bytes(encoder.transfer(0), "big") >> 6)


def test_a_stuck_encoder_repeats_its_last_frame() -> None:
    encoder = AbsoluteEncoder(lambda t: t / 1e6)  # one degree per millisecond
    first = encoder.frame(5_000_000)
    encoder.set_fault("stuck")
    assert encoder.frame(9_000_000) == first


@dataclass
class FakePort:
    filters: list[dict[str, object]] | None = None
    sent: list[tuple[int, bytes, bool, int | None]] = field(default_factory=list)
    on_record: object = None

    def set_filters(self, filters: list[dict[str, object]] | None) -> None:
        self.filters = filters

    def send_frame(self, can_id: int, data: bytes, extended: bool = False,
                   at_ns: int | None = None) -> None:
        self.sent.append((can_id, data, extended, at_ns))


class StillNode:
    """A board's node outside any kernel, at bus time 0."""

    name = "test"
    now = 0

    def call_at(self, when_ns: int, callback: object) -> None:
        pass


def controller(high_first: bool) -> tuple[CanController, FakePort]:
    port = FakePort()
    cpu = Cpu(StillNode(), 150_000_000, search_high_first=high_first)  # type: ignore[arg-type]
    return CanController("test CAN", port, cpu), port  # type: ignore[arg-type]


def rx(ctrl: CanController, can_id: int, data: bytes = b"\x01", extended: bool = False) -> None:
    flags = p.FLAG_EXTENDED if extended else 0
    ctrl._on_record((0, 1000, can_id, flags, len(data), data.ljust(8, b"\x00")))


def test_acceptance_masks_route_frames_and_become_the_kernel_filter() -> None:
    ctrl, port = controller(high_first=True)
    ctrl.configure_rx(2, 0x100, mask=0x7F0)  # 0x100..0x10F
    ctrl.configure_rx(9, 0x105)  # exactly 0x105
    ctrl.configure_rx(4, 0x18FF0000, mask=0x1FFF0000, extended=True)
    assert port.filters is not None and len(port.filters) == 3
    rx(ctrl, 0x105)  # eCAN searches from mailbox 31 down: 9 before 2
    rx(ctrl, 0x10A)
    rx(ctrl, 0x18FF1234, extended=True)
    rx(ctrl, 0x200)
    assert [ctrl.read(n).can_id if ctrl.mailboxes[n].frame else None for n in (9, 2, 4)] == [
        0x105, 0x10A, 0x18FF1234]
    assert ctrl.dropped == 1  # 0x200: the kernel would not have shipped it at all


def test_dcan_searches_from_the_lowest_mailbox() -> None:
    ctrl, _ = controller(high_first=False)
    ctrl.configure_rx(2, 0x100, mask=0x7F0)
    ctrl.configure_rx(9, 0x105)
    rx(ctrl, 0x105)
    assert ctrl.mailboxes[2].frame is not None and ctrl.mailboxes[9].frame is None


def test_receive_overrun_is_counted_and_overwrite_protection_moves_on() -> None:
    ctrl, _ = controller(high_first=False)
    ctrl.configure_rx(0, 0x300)
    rx(ctrl, 0x300, b"\x01")
    rx(ctrl, 0x300, b"\x02")  # firmware did not read mailbox 0 in between
    assert ctrl.mailboxes[0].overruns == 1 and ctrl.read(0).data == b"\x02"  # type: ignore[union-attr]
    ctrl.configure_rx(1, 0x301, overwrite_protect=True)
    ctrl.configure_rx(2, 0x301, overwrite_protect=True)
    for value in (1, 2, 3):
        rx(ctrl, 0x301, bytes([value]))
    assert [ctrl.read(n).data for n in (1, 2)] == [b"\x01", b"\x02"]  # type: ignore[union-attr]
    assert ctrl.dropped == 1 and ctrl.mailboxes[1].overruns == 0


def test_transmit_mailbox_is_busy_until_its_confirmation() -> None:
    ctrl, port = controller(high_first=True)
    ctrl.configure_tx(5, 0x181)
    assert ctrl.transmit(5, b"\xaa") is True
    assert ctrl.transmit(5, b"\xbb") is False  # still pending
    ctrl._on_record((0, 2000, 0x181, p.FLAG_OWN, 1, b"\xaa".ljust(8, b"\x00")))
    assert ctrl.transmit(5, b"\xcc") is True
    assert [sent[1] for sent in port.sent] == [b"\xaa", b"\xcc"]
    assert ctrl.mailboxes[5].transmitted == 1


def test_error_counters_follow_iso_11898_fault_confinement() -> None:
    counters = ErrorCounters()
    for _ in range(15):
        counters.transmit_error()
    assert (counters.tec, counters.state) == (120, ErrorState.ACTIVE)
    counters.transmit_error()
    assert (counters.tec, counters.state) == (128, ErrorState.PASSIVE)
    for _ in range(100):  # alone on the bus: nobody acknowledges, TEC stays
        counters.transmit_error(ack_error=True)
    assert (counters.tec, counters.state) == (128, ErrorState.PASSIVE)
    for _ in range(15):  # bit errors, say
        counters.transmit_error()
    assert (counters.tec, counters.state) == (248, ErrorState.PASSIVE)
    counters.transmit_error()
    assert (counters.tec, counters.state) == (256, ErrorState.BUS_OFF)
    assert counters.recessive_runs(127) is ErrorState.BUS_OFF
    assert counters.recessive_runs(1) is ErrorState.ACTIVE and counters.tec == 0
    for _ in range(130):
        counters.receive_error()
    assert counters.state is ErrorState.PASSIVE
    counters.receive_ok()
    assert counters.rec == 127 and counters.state is ErrorState.ACTIVE
