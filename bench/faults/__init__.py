"""Fault campaigns: every fault kind against a system's scenarios, judged by the system's
reactions, as a table, a JUnit file and a pytest parametrisation (docs/faults.md)."""
