"""mtpi.data."""
