"""hil-bench: a hardware-in-the-loop test bench over CAN and serial for exoskeleton controllers.

The host side lives here (the simulated CAN network and its kernel, the host controller,
scenarios, timing analysis, recording); the emulated target boards live in
``firmware_emulators``.
"""

import bench.serial_url  # noqa: F401 - registers the simserial:// pyserial handler
from bench.errors import BenchError

__all__ = ["BenchError"]
__version__ = "0.1.0"
