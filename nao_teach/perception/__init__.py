"""perception layer (see DESIGN.md §2)."""
