"""mtpi.models."""
