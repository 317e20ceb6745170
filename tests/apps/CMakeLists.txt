# tests for apps/ (none yet)
