# tests for report/ (none yet)
