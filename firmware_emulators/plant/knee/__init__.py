"""The KNEE plant: one leg with a wearer, a hydraulic knee cylinder and a pressure insole."""
