"""The SAPIEN house: the scene model and loader, the simulation, perception, trajectory formats, the user simulator."""
