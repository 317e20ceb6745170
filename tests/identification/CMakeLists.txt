# tests for identification/ (none yet)
