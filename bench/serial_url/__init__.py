"""pyserial URL handler ``simserial://LINK[?socket=PATH]``, registered with pyserial's
``protocol_handler_packages`` when ``bench`` is imported, so that
``serial.serial_for_url("simserial://gui")`` reaches the kernel's serial link ``gui``."""

import serial

if __name__ not in serial.protocol_handler_packages:
    serial.protocol_handler_packages.append(__name__)
