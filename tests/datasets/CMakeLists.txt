# tests for datasets/ (none yet)
