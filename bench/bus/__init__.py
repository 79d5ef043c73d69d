"""The simulated CAN network: what the kernel and its clients both speak (protocol, wire
timing, configuration, the fault language, signals, paths), the kernel's side (server/) and
the clients' (client/)."""
