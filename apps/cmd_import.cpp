// wmrid import: foreign logs (CSV, rosbag2 sqlite3, MCAP) into run logs, with a mapping file, and
// the data-quality report of each run.
#include <cstdio>

#include "common.hpp"
#include "wmrid/datasets/import.hpp"

namespace wmrid::app {
namespace {

struct ImportArgs {
  std::string mapping, in, out;
  bool json = false;
};

void RunImport(const ImportArgs& a) {
  const ImportRequest request{a.mapping, a.in, a.out};
  ImportResult result = ImportRuns(request);
  WriteImportedRuns(request, &result);
  for (std::size_t i = 0; i < result.runs.size(); ++i) {
    const ImportedRun& run = result.runs[i];
    Say(a.json, run.name + ": " + std::to_string(run.log.size()) + " rows -> " + result.written[i] + "\n" +
                    FormatQualityText(run.quality) + "\n");
  }
  if (a.json) std::printf("%s\n", FormatImportJson(result).c_str());
}

}  // namespace

void AddImportCommand(CLI::App& app) {
  auto a = std::make_shared<ImportArgs>();
  CLI::App* sub = app.add_subcommand("import", "Convert foreign logs (CSV, ROS 2 bags) into run logs with a mapping file, and report their data quality");
  sub->add_option("--mapping", a->mapping, "mapping file (YAML or JSON): source columns or topics, units, sides, period")->required();
  sub->add_option("--in", a->in, "a folder (searched recursively) or one file")->required();
  sub->add_option("--out", a->out, "folder for the run logs (created if missing; inputs are never overwritten)")->required();
  sub->add_flag("--json", a->json, "print a JSON object on stdout (the report as text goes to stderr)");
  sub->callback([a] { RunImport(*a); });
}

}  // namespace wmrid::app
