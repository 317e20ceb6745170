// Output of `wmrid compare` (also used by `wmrid demo` and the report): the thesis-layout tables,
// the JSON of DESIGN.md §7, the regenerated FF tables and the before/after plots.
#pragma once

#include <string>

#include "common.hpp"
#include "wmrid/control/compare.hpp"

namespace wmrid::app {

// The DESIGN.md §7 "indices" object (defined in cmd_run.cpp, shared by run, score and compare).
Json IndicesJson(const TrackingIndices& x);

struct CompareSources {
  std::string plant, before, after;
  bool plant_is_model = false;
};

// Creates `folder` if needed and checks it can be written; throws InputError naming it if not.
void PrepareOutputFolder(const std::string& folder);

std::string FormatCompareTables(const CompareResult& r, const CompareOptions& o, const CompareSources& s);
Json CompareJson(const CompareResult& r, const CompareOptions& o, const CompareSources& s);

// compare.txt, compare.json, ff_tables/<trajectory>_FF_{before,after}.csv, plots/*.png.
// Returns the relative paths of the plots written (for the report).
std::vector<std::string> WriteCompareOutputs(const CompareResult& r, const CompareOptions& o,
                                             const CompareSources& s, const std::string& folder);

}  // namespace wmrid::app
