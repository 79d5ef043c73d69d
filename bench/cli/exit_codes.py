"""Exit codes, the same for every command: 0 done (a verdict that passed), 1 a verdict that
failed, 2 a mistake (one line), 130 interrupted (what it had is kept), 141 the reader of its
output went away (``| head``), as a shell reports a process that SIGPIPE ended."""

INTERRUPTED = 130
CLOSED_PIPE = 141
