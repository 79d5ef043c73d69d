"""Tests of the co-simulation kernel and its python-can interfaces (bench/bus)."""
