"""PALExo (the lower-limb exoskeleton with series elastic cylinders): its network, host,
scenarios, timing, recording, fault reactions and friction identification (Eq. 36)."""
