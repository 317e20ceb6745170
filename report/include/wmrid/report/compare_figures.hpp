// The before / after / oracle figures of a comparison: errors against time per controller (thesis
// Figs. 8.2-8.20) and, for trajectories that turn, the floor path (Figs. 6.11-6.12).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "wmrid/control/compare.hpp"
#include "wmrid/report/plot.hpp"

namespace wmrid::report {

// Each figure with its file name ("<trajectory>_path_error.png", ...), in a stable order.
std::vector<std::pair<std::string, plot::Figure>> CompareFigures(const CompareResult& result,
                                                                 const CompareOptions& options);

}  // namespace wmrid::report
