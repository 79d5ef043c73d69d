"""``python -m firmware_emulators ...`` is ``hil-bench emulate ...``."""

import sys

from bench.cli.main import main

raise SystemExit(main(["emulate", *sys.argv[1:]]))
