"""sim (being built)."""
