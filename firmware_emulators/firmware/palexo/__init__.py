"""PALExo firmware: the F28335 master and its 15 CAN nodes (docs/palexo.md)."""
