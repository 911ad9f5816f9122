"""naoqi layer (see DESIGN.md §2)."""
