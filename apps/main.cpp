// wmrid: identification and calibration of differential-drive WMRs (DESIGN.md §7).
// Subcommands live in cmd_*.cpp; app.cpp maps failures to exit statuses:
// 0 done, 2 bad input (message names file, line, column or key), 3 no usable result, 1 internal.
#include "common.hpp"

int main(int argc, char** argv) { return wmrid::app::RunCommandLine(argc, argv); }
