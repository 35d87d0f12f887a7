"""Watching a session in meshcat."""
