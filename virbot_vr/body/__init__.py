"""The robot's body in the simulation, and its face."""
