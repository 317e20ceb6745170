// wmrid: identification and calibration of differential-drive WMRs (DESIGN.md §7).
#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  CLI::App app{"wmrid: identify and calibrate the parameters of a differential-drive WMR"};
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
