"""viz layer (see DESIGN.md §2)."""
