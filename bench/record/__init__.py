"""Rerun recordings of a run: every decoded signal, bus statistics, boards, plant truth,
events and the legs in 3D, on one bus-time timeline (docs/recordings.md)."""
