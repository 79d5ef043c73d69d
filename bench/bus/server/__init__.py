"""The kernel's side of the simulated bus: the co-simulation kernel, its loop, clock,
lines and wire timing, faults it injects, serial links, its log and statistics, and how
it is started."""
