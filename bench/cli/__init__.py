"""The ``hil-bench`` command line: one module per subcommand, each with ``add_parser``."""
