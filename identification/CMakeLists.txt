# identification/ layer: see DESIGN.md §1 (not built yet)
