"""Sessions joining the layers: replay, say, check."""
