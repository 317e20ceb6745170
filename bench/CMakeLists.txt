# Google Benchmark programs (none yet)
