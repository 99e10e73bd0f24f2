"""mtpi.sim."""
