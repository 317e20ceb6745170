// The run logs a command fits: the ones named one by one, then a folder's (every *.csv in it,
// sorted by name, except those also held out), and the run names the reports use.
#pragma once

#include <set>
#include <string>
#include <vector>

namespace wmrid {

// Throws std::invalid_argument naming `folder_option` for a folder that is not one or holds no
// *.csv file, and when there is no log at all.
std::vector<std::string> CollectRunLogs(const std::vector<std::string>& logs, const std::string& folder,
                                        const std::vector<std::string>& hold_out,
                                        const std::string& folder_option = "--log-dir");

// The file's stem ("run" if it has none), made unique among `taken` with _2, _3, ... and added.
std::string UniqueRunName(const std::string& path, std::set<std::string>* taken);

}  // namespace wmrid
