"""The emulated target boards: firmware apps, board models and plant physics.

For now this holds the periodic test node used by the demo network and the kernel's tests;
the HAL and the F28379D / TMS320F28335 board models build on the same participant API.
"""
