"""mtpi.bench."""
