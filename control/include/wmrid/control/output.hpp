// What the control jobs show: one JSON serialiser per result (DESIGN.md §7's vocabulary; the
// command line prints these, the Python module returns them as dicts) and the human text.
#pragma once

#include <string>

#include "wmrid/control/jobs.hpp"
#include "wmrid/datasets/json.hpp"

namespace wmrid::control {

// {"path_length_m" | "forward_speed_mps" | "heading_rad" | "yaw_rate_radps": {"rms", "max", "ss"}}
Json ToJson(const TrackingIndices& indices);
Json ToJson(const FeasibilityReport& feasibility);
Json ToJson(const RunOutcome& outcome);
Json ToJson(const TrajectoryReport& report);
Json ToJson(const ScoreResult& result);
Json ToJson(const SimulateResult& result);
// `trajectory`, `params`: what the tuning ran on.
Json ToJson(const TuneResult& result, const std::string& trajectory, const std::string& params);

// The names of the three parameter files of a comparison, for its tables and JSON.
struct CompareSources {
  std::string plant, before, after;
  bool plant_is_model = false;  // the plant is an identified model: differences are predictions
};
Json ToJson(const CompareResult& result, const CompareSources& sources);

std::string FormatText(const RunOutcome& outcome);
std::string FormatText(const TrajectoryReport& report);
std::string FormatText(const ScoreResult& result);
std::string FormatText(const SimulateResult& result);
std::string FormatText(const TuneResult& result, const std::string& trajectory, const std::string& params,
                       double kd_over_kp);
// The thesis-layout tables of Tables 8.1-8.4, before / after / oracle, with the ratios.
std::string FormatCompareTables(const CompareResult& result, const CompareOptions& options,
                                const CompareSources& sources);

}  // namespace wmrid::control
