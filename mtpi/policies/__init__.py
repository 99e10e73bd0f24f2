"""mtpi.policies."""
