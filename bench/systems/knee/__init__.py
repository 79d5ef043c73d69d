"""KNEE (the EHA knee exoskeleton): its network, host, gait measures, timing, recording,
fault reactions, the GUI telemetry reader and its scenarios."""
