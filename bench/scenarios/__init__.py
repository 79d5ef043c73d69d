"""What every system's scenarios share: the scenario type (scenario.py), the registry that
gathers the systems' catalogs (registry.py), fault reactions, the common timing checks and the
recording wrapper. Each system's own scenarios are in bench/systems/<name>/."""
