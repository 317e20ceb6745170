// Shared plumbing of the wmrid subcommands: exit statuses (DESIGN.md §7), the `--json` printer,
// and human output on stderr.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/json.hpp"

namespace wmrid::app {

// Exit statuses of DESIGN.md §7.
inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitNoResult = 3;

// "No usable result" (solver failed, not identifiable, infeasible): the library's type.
using NoResult = wmrid::NoUsableResult;
// Thrown by a subcommand for a bad flag combination or value (exit 2).
struct BadArgument : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Prints the JSON object on stdout (the only thing `--json` prints there).
inline void PrintJson(const wmrid::Json& j) { std::printf("%s\n", DumpJson(j).c_str()); }

// Human-readable text: stderr when --json owns stdout, else stdout.
inline void Say(bool json_mode, const std::string& text) {
  std::fputs(text.c_str(), json_mode ? stderr : stdout);
}

// Progress lines go to stderr.
inline void Progress(const std::string& text) {
  std::fflush(stdout);  // keep stdout and stderr in order on a terminal
  std::fprintf(stderr, "%s\n", text.c_str());
}

// Each subcommand registers itself here (one file each: cmd_<name>.cpp).
void AddDemoCommand(CLI::App& app);       // cmd_demo.cpp
void AddCompareCommand(CLI::App& app);    // cmd_compare.cpp
void AddSimulateCommand(CLI::App& app);   // cmd_simulate.cpp
void AddCalibrateCommand(CLI::App& app);  // cmd_calibrate.cpp
void AddTrajectoryCommand(CLI::App& app); // cmd_trajectory.cpp
void AddRunCommand(CLI::App& app);        // cmd_run.cpp
void AddScoreCommand(CLI::App& app);      // cmd_score.cpp
void AddIdentifyCommand(CLI::App& app);   // cmd_identify.cpp
void AddImportCommand(CLI::App& app);     // cmd_import.cpp
void AddConvertParamsCommand(CLI::App& app);  // cmd_convert.cpp


// Registers every subcommand on `app`.
void AddAllCommands(CLI::App& app);
// Parses and runs one command line, mapping failures to the exit statuses above.
int RunCommandLine(int argc, char** argv);
int RunCommandLine(const std::vector<std::string>& args);  // without the program name

}  // namespace wmrid::app
