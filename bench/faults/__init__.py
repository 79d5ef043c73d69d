"""Fault injection across a system: the plan of a run's faults, the expected reactions and
the campaign (docs/faults.md). The language itself is :mod:`bench.bus.fault_spec`."""
