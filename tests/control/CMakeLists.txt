# tests for control/ (none yet)
