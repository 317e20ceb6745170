// The files of a comparison (wmrid compare --out, and the demo's compare/): the thesis-layout
// tables, the JSON of DESIGN.md §7, the regenerated feed-forward tables and the before/after plots.
#pragma once

#include <string>
#include <vector>

#include "wmrid/control/compare.hpp"
#include "wmrid/control/output.hpp"

namespace wmrid::report {

// Writes compare.txt, compare.json, ff_tables/<trajectory>_FF_{before,after}.csv and plots/*.png
// into `folder` (created if needed; InputError naming it if it cannot be written). Returns the
// plots' paths relative to `folder` ("plots/LC_2_path_error.png", ...).
std::vector<std::string> WriteCompareReport(const CompareResult& result, const CompareOptions& options,
                                            const control::CompareSources& sources, const std::string& folder);

}  // namespace wmrid::report
