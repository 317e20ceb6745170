// wmrid: identification and calibration of differential-drive WMRs (DESIGN.md §7).
// Subcommands live in cmd_*.cpp; this file maps failures to exit statuses:
// 0 done, 2 bad input (message names file, line, column or key), 3 no usable result, 1 internal.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "common.hpp"
#include "wmrid/datasets/error.hpp"

int main(int argc, char** argv) {
  using namespace wmrid::app;
  CLI::App app{"wmrid: identify and calibrate the physical parameters of a differential-drive WMR"};
  app.require_subcommand(1);
  for (auto add : {&AddSimulateCommand, &AddCalibrateCommand, &AddTrajectoryCommand, &AddRunCommand,
                   &AddScoreCommand, &AddIdentifyCommand}) {
    if (add) add(app);  // DEVELOPMENT ONLY: commands not linked yet are weak and null
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  } catch (const wmrid::InputError& e) {
    std::fprintf(stderr, "wmrid: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const BadArgument& e) {
    std::fprintf(stderr, "wmrid: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "wmrid: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const NoResult& e) {
    std::fprintf(stderr, "wmrid: no usable result: %s\n", e.what());
    return kExitNoResult;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wmrid: internal error: %s\n", e.what());
    return kExitInternal;
  }
  return kExitOk;
}
