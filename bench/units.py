"""Bus time is a whole number of nanoseconds (the kernel's clock, every timer, every frame's
timestamp): the one conversion to seconds, for the bench and the firmware alike."""

NS_PER_S = 1_000_000_000
