"""What firmware may call: CPU timers and execution time, CAN controllers, ADC, SPI with an
absolute encoder, GPIO, and the pins' named values. Nothing else of the host is reachable."""

from bench.bus.faults import ErrorCounters, ErrorState
from firmware_emulators.hal.adc import Adc
from firmware_emulators.hal.can import CanController, Mailbox, RxFrame
from firmware_emulators.hal.cpu import Cpu, Isr
from firmware_emulators.hal.encoder import AbsoluteEncoder, EncoderFault, decode_frame
from firmware_emulators.hal.gpio import Gpio
from firmware_emulators.hal.pins import Inputs, Outputs
from firmware_emulators.hal.spi import SpiMaster

__all__ = [
    "AbsoluteEncoder", "Adc", "CanController", "Cpu", "EncoderFault", "ErrorCounters",
    "ErrorState", "Gpio", "Inputs", "Isr", "Mailbox", "Outputs", "RxFrame", "SpiMaster",
    "decode_frame",
]
