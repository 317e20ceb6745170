// Files of `wmrid compare` (also written by `wmrid demo`): the thesis-layout tables, the JSON of
// DESIGN.md §7, the regenerated FF tables and the before/after plots.
#pragma once

#include <string>
#include <vector>

#include "wmrid/control/output.hpp"

namespace wmrid::app {

using control::CompareSources;

// Creates `folder` if needed and checks it can be written; throws InputError naming it if not.
void PrepareOutputFolder(const std::string& folder);

// compare.txt, compare.json, ff_tables/<trajectory>_FF_{before,after}.csv, plots/*.png.
// Returns the relative paths of the plots written (for the report).
std::vector<std::string> WriteCompareOutputs(const CompareResult& r, const CompareOptions& o,
                                             const CompareSources& s, const std::string& folder);

}  // namespace wmrid::app
