"""estimation layer (see DESIGN.md §2)."""
