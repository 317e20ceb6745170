# tests for calibration/ (none yet)
