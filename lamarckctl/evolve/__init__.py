"""evolve (being built)."""
