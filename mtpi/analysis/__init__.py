"""mtpi.analysis."""
