"""Build hook: a wheel carries the repository's DBC files as package data (``bench/dbc/``).

``dbc/`` at the top of the repository stays the one source (the user's layout); this copies it
into the build at build time, so there are never two hand-kept copies. Everything else is in
``pyproject.toml``; ``bench.contract.dbc.shipped_dbc`` finds the files in either place.

And the one thing pyproject.toml cannot say: the C extensions, the wire model
(``bench/bus/_wire.c``, the model itself in ``bench/bus/wire_bits.h``), the kernel's native
core (``bench/bus/server/_core.c``: its lines, the delivery of what they carry, the records
taken in, signals and the BLF log's objects) and the inner loops of ``hil-bench decode``
(``bench/decode/_speedups.c``). All are required: the install needs a C compiler and Python's
headers, as any C extension does, and each piece of logic has one implementation.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_py import build_py


class BuildPyWithDbc(build_py):
    def run(self) -> None:
        super().run()
        if self.editable_mode:  # an editable install reads the checkout's dbc/ directly
            return
        target = Path(self.build_lib) / "bench" / "dbc"
        target.mkdir(parents=True, exist_ok=True)
        for source in sorted(Path(__file__).resolve().parent.joinpath("dbc").glob("*.dbc")):
            shutil.copy2(source, target / source.name)


setup(cmdclass={"build_py": BuildPyWithDbc},
      ext_modules=[Extension("bench.bus._wire", ["bench/bus/_wire.c"],
                             depends=["bench/bus/wire_bits.h"]),
                   Extension("bench.bus.server._core",
                             ["bench/bus/server/_core.c", "bench/bus/server/_line.c",
                              "bench/bus/server/_delivery.c", "bench/bus/server/_blf.c",
                              "bench/bus/server/_accept.c", "bench/bus/server/_signals.c",
                              "bench/bus/server/_yields.c"],
                             depends=["bench/bus/wire_bits.h", "bench/bus/server/core.h"]),
                   Extension("bench.decode._speedups", ["bench/decode/_speedups.c"]),
                   Extension("bench.contract._e2e", ["bench/contract/_e2e.c"],
                             depends=["bench/contract/e2e_crc.h"]),
                   # the plants' physics: Python's floating-point results to the bit, so no
                   # fused multiply-adds where a CPU has them
                   Extension("firmware_emulators._friction", ["firmware_emulators/_friction.c"],
                             depends=["firmware_emulators/stribeck.h"],
                             extra_compile_args=["-ffp-contract=off"]),
                   Extension("firmware_emulators.plant._gait",
                             ["firmware_emulators/plant/_gait.c"],
                             extra_compile_args=["-ffp-contract=off"]),
                   # the board model, one for Python and C firmware (the C boards compile the
                   # same sources into their own shared objects: firmware_emulators/c_firmware.py)
                   Extension("firmware_emulators.hal._model",
                             ["firmware_emulators/hal/_model.c",
                              "firmware_emulators/hal/_model_can.c",
                              "firmware_emulators/hal/_model_io.c",
                              "firmware_emulators/hal/_model_random.c",
                              "firmware_emulators/c_board/src/model_random.c",
                              "firmware_emulators/c_board/src/model_spi.c",
                              "firmware_emulators/c_board/src/model_spi_fifo.c",
                              "firmware_emulators/c_board/src/model_int_lines.c",
                              "firmware_emulators/c_board/src/model_adc.c",
                              "firmware_emulators/c_board/src/model_sci.c",
                              "firmware_emulators/c_board/src/model_sci_int.c",
                              "firmware_emulators/c_board/src/model_cpu.c",
                              "firmware_emulators/c_board/src/model_can.c",
                              "firmware_emulators/c_board/src/model_e2e.c"],
                             include_dirs=["firmware_emulators/c_board/src", "bench/contract",
                                           "bench/bus"],
                             extra_compile_args=["-ffp-contract=off"],  # (the noise's doubles)
                             depends=["firmware_emulators/c_board/src/model.h",
                                      "firmware_emulators/hal/_model.h",
                                      "bench/contract/e2e_crc.h", "bench/bus/wire_bits.h"]),
                   Extension("firmware_emulators.plant.palexo._physics",
                             ["firmware_emulators/plant/palexo/_physics.c"],
                             depends=["firmware_emulators/stribeck.h"],
                             extra_compile_args=["-ffp-contract=off"])])
