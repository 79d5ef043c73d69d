"""HIL scenarios: each reproduces one experiment, runs the network, and returns measurements
with units and limits (``hil-bench run``, ``hil-bench list``)."""
