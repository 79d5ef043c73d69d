"""The KNEE GUI link's host side: reading telemetry frames from any pyserial port, the live
view, and the CSV the paper's GUI would have saved."""
