# models tests (none yet)
