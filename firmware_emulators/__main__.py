"""``python -m firmware_emulators ...`` is ``hil-bench emulate ...`` (with only that
subcommand imported: every board of a network starts this way)."""

import sys

from bench.cli import emulate_cmd
from bench.cli.main import main

raise SystemExit(main(["emulate", *sys.argv[1:]], modules=(emulate_cmd,)))
