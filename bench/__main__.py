"""``python -m bench`` is ``hil-bench``."""

from bench.cli.main import main

raise SystemExit(main())
