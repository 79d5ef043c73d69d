"""The KNEE exoskeleton's firmware: the F28379D main controller and the EHA node."""
