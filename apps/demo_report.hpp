// The demo's three summary tables (calibration against Appendix B, identified parameters against
// nominal and truth, tracking before / after / oracle) and the HTML report that puts them together
// with the plots. The tables are built once and printed both as text and as HTML.
#pragma once

#include <string>
#include <vector>

#include "wmrid/control/compare.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/identification/pipeline.hpp"

namespace wmrid::app {

struct SummaryTable {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> notes;
};

std::string FormatSummaryTable(const SummaryTable& t);

// Fitted bench coefficients +- sigma against the thesis's Appendix B values (nominal) and the
// synthetic generator's truth.
// `label` names the file in the table's title.
SummaryTable CalibrationSummary(const RobotConfig& nominal, const RobotConfig& truth,
                                const std::string& calibration_file, const std::string& label);

// Identified parameters (those with a sigma in the identified file, and the base combinations)
// against nominal and truth, from the identification's result.
SummaryTable IdentificationSummary(const RobotConfig& nominal, const RobotConfig& truth, const id::IdentifyResult& result,
                                   const std::string& label, std::vector<std::string>* remarks);

// RMS path error before / after / oracle per trajectory and controller, with the acceptance checks (FF to a third of its nominal error and near the oracle, CT near the oracle).
SummaryTable TrackingSummary(const CompareResult& r, const CompareOptions& o);

struct ReportInputs {
  std::string out_dir;                       // the report is out_dir/report.html; paths relative to it
  SummaryTable calibration, identification, tracking;
  std::vector<std::string> identification_remarks;
  std::vector<std::string> summary;          // headline findings, one line each
  std::vector<std::string> calibration_plots, identification_plots, compare_plots;  // relative paths
  std::string thesis_pattern;
  std::string compare_text;
  bool plant_is_model = false;
  double seconds = 0;
};

// Writes out_dir/report.html (whole, then renamed).
void WriteHtmlReport(const ReportInputs& in);

}  // namespace wmrid::app
