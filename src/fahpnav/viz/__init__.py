"""Pictures at the edge: trajectory figures, animations, sweep plots (matplotlib)."""
