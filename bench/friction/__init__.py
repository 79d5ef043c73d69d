"""Friction identification for the PALExo cylinders (PALEXO §III.D, Eq. 36-42)."""
