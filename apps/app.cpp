#include <cstdio>
#include <exception>

#include "common.hpp"
#include "wmrid/datasets/error.hpp"

namespace wmrid::app {

void AddAllCommands(CLI::App& app) {
  app.require_subcommand(1);
  for (auto add : {&AddDemoCommand, &AddSimulateCommand, &AddCalibrateCommand, &AddTrajectoryCommand,
                   &AddRunCommand, &AddScoreCommand, &AddIdentifyCommand, &AddCompareCommand,
                   &AddImportCommand, &AddConvertParamsCommand}) {
    add(app);
  }
}

int RunCommandLine(int argc, char** argv) {
  CLI::App app{"wmrid: identify and calibrate the physical parameters of a differential-drive WMR"};
  AddAllCommands(app);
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
  } catch (const wmrid::NoUsableResult& e) {
    std::fprintf(stderr, "wmrid: no usable result: %s\n", e.what());
    return kExitNoResult;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wmrid: internal error: %s\n", e.what());
    return kExitInternal;
  }
  return kExitOk;
}

int RunCommandLine(const std::vector<std::string>& args) {
  std::vector<std::string> copy = args;
  copy.insert(copy.begin(), "wmrid");
  std::vector<char*> argv;
  for (auto& a : copy) argv.push_back(a.data());
  return RunCommandLine(static_cast<int>(argv.size()), argv.data());
}

}  // namespace wmrid::app
