"""workers (being built)."""
