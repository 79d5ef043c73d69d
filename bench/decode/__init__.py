"""Decoding bus traffic with the DBC files: in bulk for logs, frame by frame live."""
