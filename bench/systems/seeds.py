"""The seed systems, one line each: its package under ``bench.systems`` lists its scenarios
and its default fault campaign (``catalog.py``), which the scenario registry gathers. Light on
purpose: the command line's parsers name the systems without importing them."""

SYSTEMS = (
    "palexo",
    "knee",
    "transp",
)
