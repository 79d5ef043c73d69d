"""Timing analysis: bus load and worst-case response times (static), and later the statistics
of recorded runs and their regression baselines."""
