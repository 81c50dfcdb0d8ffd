"""brain (being built)."""
