"""The processes boards run in: one board (runner.py), several packed in one process,
and boards whose CAN is a python-can bus in real time (realtime*.py, kernel_signals.py)."""
