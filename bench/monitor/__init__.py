"""The live bus monitor (``hil-bench monitor``)."""
