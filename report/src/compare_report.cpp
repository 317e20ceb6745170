#include "wmrid/report/compare_report.hpp"

#include <filesystem>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/report/compare_figures.hpp"

namespace wmrid::report {

std::vector<std::string> WriteCompareReport(const CompareResult& r, const CompareOptions& o,
                                            const control::CompareSources& s, const std::string& folder) {
  namespace fs = std::filesystem;
  PrepareOutputFolder(folder);
  WriteFileAtomic((fs::path(folder) / "compare.txt").string(), control::FormatCompareTables(r, o, s));
  WriteFileAtomic((fs::path(folder) / "compare.json").string(), DumpJson(control::ToJson(r, s)) + "\n");
  // The regenerated feed-forward tables, ready to load into the robot.
  const fs::path ff_dir = fs::path(folder) / "ff_tables";
  fs::create_directories(ff_dir);
  for (const auto& run : r.runs) {
    if (run.ff_table.t_s.empty() || run.params == ParamSet::kOracle || run.controller != "FF") continue;
    const std::string name = run.trajectory + "_FF_" + ParamSetName(run.params) + ".csv";
    const std::string params = run.params == ParamSet::kAfter ? s.after : s.before;
    WriteFileAtomic((ff_dir / name).string(),
                    FormatCsv({{"format", "wmrid-ff-table 1"}, {"trajectory", run.trajectory}, {"params", params}},
                              {"t_s", "dac_left_V", "dac_right_V"},
                              {run.ff_table.t_s, run.ff_table.dac_left_V, run.ff_table.dac_right_V}));
  }
  const fs::path plot_dir = fs::path(folder) / "plots";
  fs::create_directories(plot_dir);
  std::vector<std::string> written;
  for (const auto& [name, figure] : CompareFigures(r, o)) {
    plot::SavePng(figure, (plot_dir / name).string());
    written.push_back("plots/" + name);
  }
  return written;
}

}  // namespace wmrid::report
