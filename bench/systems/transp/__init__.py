"""TRANSP (the transparent hip-knee-ankle exoskeleton): its network, host and transparent
control law, measures, timing, recording, fault reactions, friction fit (Eq. 7), scenarios."""
