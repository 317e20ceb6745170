// The demo's summary (wmrid demo): three tables (calibration against Appendix B, identified
// parameters against nominal and truth, tracking before / after / oracle) and the HTML report that
// puts them together with the figures. The tables are built once from the steps' results and
// shown both as text and as HTML.
#pragma once

#include <string>
#include <vector>

#include "wmrid/control/compare.hpp"
#include "wmrid/control/output.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/identification/pipeline.hpp"

namespace wmrid::report {

struct SummaryTable {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> notes;
};

// The table as aligned text: title, header, rows (first column left-aligned, others right), notes.
std::string FormatSummaryTable(const SummaryTable& table);

// Fitted bench coefficients +- sigma (`calibrated`: nominal with the calibration file applied,
// `calibration_std` its std section) against the thesis's Appendix B values (nominal) and the
// synthetic generator's truth. `label` names the calibration file in the title.
SummaryTable CalibrationSummary(const RobotConfig& nominal, const RobotConfig& truth, const RobotConfig& calibrated,
                                const ParamStd& calibration_std, const std::string& label);

// Identified parameters (those with a sigma in the identified file, and the base combinations)
// against nominal and truth. Appends to *remarks (if given) what the data could not determine and
// the identification's warnings.
SummaryTable IdentificationSummary(const RobotConfig& nominal, const RobotConfig& truth, const id::IdentifyResult& result,
                                   const std::string& label, std::vector<std::string>* remarks);

// RMS path error before / after / oracle per trajectory and controller, with the acceptance
// checks: FF to a third of its nominal error and near the oracle, CT near the oracle.
SummaryTable TrackingSummary(const CompareResult& result, const CompareOptions& options);

// What the demo's steps produced.
struct DemoResult {
  RobotConfig nominal, truth;
  RobotConfig calibrated;          // nominal with the calibration applied
  ParamStd calibration_std;        // the calibration file's std section
  id::IdentifyResult identification;
  CompareResult compare;
  CompareOptions compare_options;
  control::CompareSources compare_sources;
  std::string calibration_file, identified_file;  // as the tables name them
  std::vector<std::string> compare_plots;          // relative to the comparison's folder
  double seconds = 0;                              // the demo's run time so far
};

// What the demo prints: the three tables and the test of the thesis's explanation.
std::string FormatDemoSummary(const DemoResult& result);

// Writes folder/report.html (whole, then renamed): the tables, headline findings, and the figures
// of folder/calibration/, folder/identification/ and folder/compare/ (paths relative to folder).
void WriteDemoReport(const DemoResult& result, const std::string& folder);

}  // namespace wmrid::report
