# wmrid command line (not built yet)
