# datasets/ layer: readers and writers of the shipped formats (not built yet)
