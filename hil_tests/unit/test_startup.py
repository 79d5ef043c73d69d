"""What a command's start-up imports: every ``hil-bench`` command builds the whole parser
(the scenario registry with it), so a heavy library imported there is paid by ``decode`` on a
ten-line log as much as by ``run``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from bench.contract.dbc import shipped_dbc

CHECK = """
import sys
from pathlib import Path
from bench.cli.main import build_parser
from bench.cli.dbc_args import ANY, ChannelDbc, DbcMap
from bench.decode.file_decode import decode_file
import cantools, io
build_parser()
db = cantools.database.load_file(sys.argv[1])
log = Path(sys.argv[2])
log.write_text("(1.000000) can0 120#0102030405060708\\n")
decode_file(DbcMap([ChannelDbc(ANY, None, Path(sys.argv[1]), db)]), log, None, "jsonl",
            io.StringIO())
print(" ".join(sorted(m for m in ("scipy", "pyarrow") if m in sys.modules)))
"""


def test_the_parser_and_a_text_decode_import_neither_scipy_nor_pyarrow(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, "-c", CHECK, str(shipped_dbc("palexo_left.dbc")),
                           str(tmp_path / "one.log")], capture_output=True, text=True,
                          timeout=60, check=True)
    assert done.stdout.split() == []
