"""The vocabulary everything shares: CDs, errors, data files, geometry, the event stream, the world state."""
