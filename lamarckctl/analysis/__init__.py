"""analysis (being built)."""
