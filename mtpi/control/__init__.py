"""mtpi.control."""
