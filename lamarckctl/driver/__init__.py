"""driver (being built)."""
