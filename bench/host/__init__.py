"""The host side of a network: DBC-driven frame protection, checking and (later) the host
controller node."""
