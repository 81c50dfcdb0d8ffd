"""learn (being built)."""
